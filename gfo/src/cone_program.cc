#include "bigrasp/gfo/cone_program.h"

#include <sstream>
#include <stdexcept>

#include "bigrasp/gfo/internal/fail.h"
#include "interior_point_solver.h"

namespace bigrasp::gfo {
using bigrasp::internal::Fail;

const char* ToString(ConeStatus s) {
  switch (s) {
    case ConeStatus::kOptimal:
      return "optimal";
    case ConeStatus::kPrimalInfeasible:
      return "primal_infeasible";
    case ConeStatus::kDualInfeasible:
      return "dual_infeasible";
    case ConeStatus::kMaxIterations:
      return "max_iterations";
    case ConeStatus::kNumericalError:
      return "numerical_error";
  }
  return "unknown";
}

std::string ConeSolverSummary::BriefReport() const {
  std::ostringstream o;
  o << ToString(status) << ": iterations " << iterations << ", primal " << primal_objective
    << ", dual " << dual_objective << ", gap " << gap << ", pres " << primal_residual << ", dres "
    << dual_residual;
  if (status == ConeStatus::kPrimalInfeasible || status == ConeStatus::kDualInfeasible)
    o << ", certificate residual " << certificate_residual;
  if (!message.empty()) o << " (" << message << ")";
  return o.str();
}

int ConeProgram::num_block_vars() const {
  int n = 0;
  for (int s : block_sizes) n += s;
  return n;
}

int ConeProgram::block_offset(int k) const {
  int o = 0;
  for (int i = 0; i < k; ++i) o += block_sizes[i];
  return o;
}

Eigen::MatrixXd ConeProgram::DenseG() const {
  const int n = num_vars();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(num_rows(), n);
  std::vector<int> off(num_blocks());
  for (int k = 0, o = 0; k < num_blocks(); ++k) {
    off[k] = o;
    o += block_sizes[k];
  }
  for (int r = 0; r < num_rows(); ++r) {
    const int k = row_block[r];
    if (k >= 0) G.row(r).segment(off[k], block_sizes[k]) = G_block.row(r).head(block_sizes[k]);
    if (num_globals > 0) G.row(r).tail(num_globals) = G_global.row(r);
  }
  return G;
}

Eigen::MatrixXd ConeProgram::DenseP() const {
  const int n = num_vars();
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  int o = 0;
  for (int k = 0; k < num_blocks(); ++k) {
    if (!P_blocks.empty()) P.block(o, o, block_sizes[k], block_sizes[k]) = P_blocks[k];
    o += block_sizes[k];
  }
  if (P_globals.size() > 0) P.bottomRightCorner(num_globals, num_globals) = P_globals;
  return P;
}

bool ConeProgram::IsValid(std::string* why) const {
  for (int k = 0; k < num_blocks(); ++k)
    if (block_sizes[k] < 1 || block_sizes[k] > kMaxConeBlockSize)
      return Fail(why, "block_sizes[" + std::to_string(k) + "]: must be in [1, 6]");
  if (num_globals < 0 || num_globals > kMaxConeGlobals)
    return Fail(why, "num_globals: must be in [0, 4]");
  const int n = num_vars(), m = num_rows(), p = num_equalities();
  if (n == 0) return Fail(why, "no variables");
  if (num_rows() == 0) return Fail(why, "no inequality rows (K must not be empty)");
  if (c.size() != n) return Fail(why, "c: size must be num_vars");
  if (A.rows() != p || (p > 0 && A.cols() != n)) return Fail(why, "A: must be p x num_vars");
  if (!P_blocks.empty()) {
    if (static_cast<int>(P_blocks.size()) != num_blocks())
      return Fail(why, "P_blocks: one per block or none");
    for (int k = 0; k < num_blocks(); ++k) {
      const Eigen::MatrixXd& Pk = P_blocks[k];
      if (Pk.rows() != block_sizes[k] || Pk.cols() != block_sizes[k])
        return Fail(why, "P_blocks[" + std::to_string(k) + "]: wrong shape");
      if (!Pk.allFinite() ||
          (Pk - Pk.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + Pk.cwiseAbs().maxCoeff()))
        return Fail(why, "P_blocks[" + std::to_string(k) + "]: not finite and symmetric");
    }
  }
  if (P_globals.size() > 0 && (P_globals.rows() != num_globals || P_globals.cols() != num_globals))
    return Fail(why, "P_globals: must be num_globals square");
  if (num_linear < 0 || num_linear > m) return Fail(why, "num_linear: out of range");
  int rows = num_linear;
  for (int q : cone_sizes) {
    if (q < 2) return Fail(why, "cone_sizes: each cone needs >= 2 rows");
    rows += q;
  }
  if (rows != m) return Fail(why, "h: size must be num_linear + sum(cone_sizes)");
  if (static_cast<int>(row_block.size()) != m) return Fail(why, "row_block: one entry per row");
  if (G_block.rows() != m) return Fail(why, "G_block: one row per inequality row");
  if (G_global.rows() != m || G_global.cols() != num_globals)
    return Fail(why, "G_global: must be num_rows x num_globals");
  for (int r = 0; r < m; ++r) {
    const int k = row_block[r];
    if (k < -1 || k >= num_blocks()) return Fail(why, "row_block: index out of range");
    const int used = k >= 0 ? block_sizes[k] : 0;
    for (int j = used; j < kMaxConeBlockSize; ++j)
      if (G_block(r, j) != 0.0)
        return Fail(why, "G_block row " + std::to_string(r) + ": entries beyond its block");
  }
  for (int o = num_linear, j = 0; j < static_cast<int>(cone_sizes.size()); o += cone_sizes[j], ++j)
    for (int r = o + 1; r < o + cone_sizes[j]; ++r)
      if (row_block[r] != row_block[o])
        return Fail(why, "cone " + std::to_string(j) + ": its rows must share one block");
  if (!c.allFinite() || !b.allFinite() || !h.allFinite() || !A.allFinite() ||
      !G_block.allFinite() || !G_global.allFinite() || !P_globals.allFinite())
    return Fail(why, "data: not finite");
  return true;
}

bool ConeSolverOptions::IsValid(std::string* why) const {
  if (!(feasibility_tolerance > 0)) return Fail(why, "feasibility_tolerance: must be > 0");
  if (!(dual_feasibility_tolerance > 0))
    return Fail(why, "dual_feasibility_tolerance: must be > 0");
  if (!(absolute_gap_tolerance > 0)) return Fail(why, "absolute_gap_tolerance: must be > 0");
  if (!(relative_gap_tolerance > 0)) return Fail(why, "relative_gap_tolerance: must be > 0");
  if (max_iterations < 1) return Fail(why, "max_iterations: must be >= 1");
  if (!(step_fraction > 0 && step_fraction < 1)) return Fail(why, "step_fraction: in (0, 1)");
  if (!(static_regularization >= 0)) return Fail(why, "static_regularization: must be >= 0");
  if (!(fallback_regularization >= 0)) return Fail(why, "fallback_regularization: must be >= 0");
  if (max_refinement_steps < 0) return Fail(why, "max_refinement_steps: must be >= 0");
  if (!(min_step > 0)) return Fail(why, "min_step: must be > 0");
  if (!(refinement_tolerance > 0)) return Fail(why, "refinement_tolerance: must be > 0");
  if (!(refinement_stall_ratio > 0 && refinement_stall_ratio <= 1))
    return Fail(why, "refinement_stall_ratio: in (0, 1]");
  if (!(schur_regularization >= 0)) return Fail(why, "schur_regularization: must be >= 0");
  if (!(direction_error_tolerance > 0)) return Fail(why, "direction_error_tolerance: must be > 0");
  if (!(warm_start_margin > 0)) return Fail(why, "warm_start_margin: must be > 0");
  if (!(initial_interior_margin >= 0)) return Fail(why, "initial_interior_margin: must be >= 0");
  if (!(certificate_tolerance_factor >= 1))
    return Fail(why, "certificate_tolerance_factor: must be >= 1");
  return true;
}

struct ConeProgramSolver::Workspace {
  internal::InteriorPointSolver solver;
};

ConeProgramSolver::ConeProgramSolver() : ws_(std::make_unique<Workspace>()) {}
ConeProgramSolver::~ConeProgramSolver() = default;

ConeSolverSummary ConeProgramSolver::Solve(const ConeProgram& program,
                                           const ConeSolverOptions& options,
                                           const ConeWarmStart& warm_start) {
  std::string why;
  if (!program.IsValid(&why)) throw std::invalid_argument("ConeProgram: " + why);
  if (!options.IsValid(&why)) throw std::invalid_argument("ConeSolverOptions: " + why);
  return ws_->solver.Solve(program, options, warm_start);
}

ConeSolverSummary SolveConeProgram(const ConeProgram& program, const ConeSolverOptions& options,
                                   const ConeWarmStart& warm_start) {
  ConeProgramSolver solver;
  return solver.Solve(program, options, warm_start);
}

}  // namespace bigrasp::gfo
