#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace bigrasp::gfo {

/// Largest number of variables in one block of a ConeProgram.
inline constexpr int kMaxConeBlockSize = 6;
/// Largest number of global (dense) variables of a ConeProgram.
inline constexpr int kMaxConeGlobals = 4;

/// A second-order cone program in the standard form of Vandenberghe (2010):
///
///     minimise    (1/2) x'Px + c'x
///     subject to  A x = b
///                 G x + s = h,   s in K = R+^l x Q^{q_1} x ... x Q^{q_N}
///
/// with Q^q = {(u0, u1) in R x R^{q-1} : u0 >= ||u1||}.
///
/// Structure (what makes the solve linear in the number of blocks): the
/// variables are x = [x_0, ..., x_{B-1}, x_g], where x_k is a small block of
/// block_sizes[k] variables and x_g are num_globals dense "global" variables.
/// Every inequality row r touches only one block row_block[r] (or none, -1)
/// plus the globals; the rows of one cone share one block. P is block diagonal
/// (one block per x_k, plus P_globals on x_g). A is dense (few rows).
/// Row r of G is therefore stored as G_block.row(r) (its first
/// block_sizes[row_block[r]] entries; the rest must be zero) and
/// G_global.row(r).
struct ConeProgram {
  std::vector<int> block_sizes;  ///< each in [1, kMaxConeBlockSize]
  int num_globals = 0;           ///< dense variables at the end of x, <= kMaxConeGlobals

  /// Quadratic objective blocks: empty (P = 0), or one symmetric PSD matrix per
  /// block (block_sizes[k] square). P_globals: empty or num_globals square.
  std::vector<Eigen::MatrixXd> P_blocks;
  Eigen::MatrixXd P_globals;
  Eigen::VectorXd c;  ///< num_vars()

  Eigen::MatrixXd A;  ///< p x num_vars() (p may be 0)
  Eigen::VectorXd b;  ///< p

  int num_linear = 0;           ///< l: the first l rows of G are R+ rows
  std::vector<int> cone_sizes;  ///< q_j >= 2, rows after the linear ones, in order
  std::vector<int> row_block;   ///< num_rows(): block of row r, or -1 (globals only)
  Eigen::Matrix<double, Eigen::Dynamic, kMaxConeBlockSize, Eigen::RowMajor>
      G_block;               ///< num_rows() x kMaxConeBlockSize
  Eigen::MatrixXd G_global;  ///< num_rows() x num_globals
  Eigen::VectorXd h;         ///< num_rows()

  int num_blocks() const { return static_cast<int>(block_sizes.size()); }
  int num_block_vars() const;  ///< sum of block_sizes
  int num_vars() const { return num_block_vars() + num_globals; }
  int num_rows() const { return static_cast<int>(h.size()); }
  int num_equalities() const { return static_cast<int>(b.size()); }
  bool has_quadratic() const { return !P_blocks.empty() || P_globals.size() > 0; }
  int block_offset(int k) const;  ///< index of x_k's first variable in x (O(k))

  /// The dense matrices the structured fields describe (for tests and the
  /// dense reference KKT path).
  Eigen::MatrixXd DenseG() const;
  Eigen::MatrixXd DenseP() const;

  /// Checks shapes, finiteness and the structure rules above.
  bool IsValid(std::string* why) const;
};

/// Options of the interior-point solver. Tolerances are relative to the
/// problem data (the caller normalises the problem so that its data are O(1)).
struct ConeSolverOptions {
  double feasibility_tolerance = 1e-9;       ///< primal/dual residual, relative to max(1, |data|)
  double dual_feasibility_tolerance = 1e-9;  ///< dual residual (proof of optimality only)
  double absolute_gap_tolerance = 1e-9;      ///< s'z (objective units)
  double relative_gap_tolerance = 1e-9;      ///< s'z / |objective|
  int max_iterations = 200;
  double step_fraction = 0.99;           ///< fraction of the maximum step to the cone boundary
  double static_regularization = 1e-13;  ///< delta added to the KKT diagonal (ECOS)
  /// delta of an iteration whose Newton systems the static delta cannot solve
  /// (nearly singular blocks); iterative refinement removes most of its error.
  double fallback_regularization = 1e-8;
  int max_refinement_steps = 4;  ///< iterative refinement against the exact KKT
  /// Refinement stops at residual / (1 + |rhs|) below this: two decades under the 1e-9 tolerances.
  double refinement_tolerance = 1e-11;
  /// Refinement also stops when a step keeps more than this fraction of the residual.
  double refinement_stall_ratio = 0.5;
  /// Added to a singular Schur complement at levels 1-2, times max(1, max |S_ij|).
  double schur_regularization = 1e-10;
  /// A level's direction is taken at this KKT error: healthy ones <= 1e-9, broken >= 1e-2.
  double direction_error_tolerance = 1e-6;
  /// Warm-start s and z are shifted to this smallest eigenvalue, off the cone boundary.
  double warm_start_margin = 1e-2;
  /// Cold-start s, z outside K or nearer its boundary than this x max(1, |s|): shifted (CVXOPT).
  double initial_interior_margin = 1e-8;
  /// A certificate's residual, recomputed on the data, may be this x feasibility_tolerance x scale.
  double certificate_tolerance_factor = 10.0;
  double min_step = 1e-10;     ///< a shorter step counts as a stall
  bool use_dense_kkt = false;  ///< reference path: dense LU of the reduced KKT
  bool verbose = false;        ///< one line per iteration on stderr

  bool IsValid(std::string* why) const;
};

enum class ConeStatus {
  kOptimal,
  kPrimalInfeasible,
  kDualInfeasible,
  kMaxIterations,
  kNumericalError
};
const char* ToString(ConeStatus s);

/// Result of ConeProgramSolver::Solve. For kOptimal, (x, s) is primal and
/// (y, z) dual optimal. For kPrimalInfeasible, (y, z) is a certificate
/// normalised so that b'y + h'z = -1, with z in K and A'y + G'z ~ 0
/// (certificate_residual = ||A'y + G'z||, verified after the solve). For
/// kDualInfeasible, (x, s) is a certificate with c'x = -1, s in K,
/// A x ~ 0, G x + s ~ 0 (certificate_residual = ||(Ax, Gx + s)||).
struct ConeSolverSummary {
  ConeStatus status = ConeStatus::kNumericalError;
  std::string message;
  int iterations = 0;
  double primal_objective = 0.0;  ///< (1/2)x'Px + c'x
  double dual_objective = 0.0;
  double gap = 0.0;              ///< s'z
  double relative_gap = 0.0;     ///< gap / max(|primal|, |dual|), or gap if both ~0
  double primal_residual = 0.0;  ///< max(|Ax-b|/max(1,|b|), |Gx+s-h|/max(1,|h|))
  double dual_residual = 0.0;    ///< |Px + A'y + G'z + c| / max(1,|c|)
  double certificate_residual = 0.0;
  Eigen::VectorXd x, s, y, z;

  std::string BriefReport() const;
};

/// An optional starting point. x (and optionally s, z, y) of matching sizes;
/// s and z are shifted into the interior of K if needed.
struct ConeWarmStart {
  Eigen::VectorXd x, s, y, z;
  bool empty() const { return x.size() == 0; }
};

/// Primal-dual interior-point method with Nesterov-Todd scaling and Mehrotra's
/// predictor-corrector (Vandenberghe 2010; Domahidi, Chu, Boyd 2013).
/// - P = 0: the homogeneous self-dual embedding (conelp / ECOS), which detects
///   primal and dual infeasibility and returns certificates.
/// - P != 0: the infeasible-start path-following method of coneqp (the
///   caller is responsible for feasibility; infeasible problems end as
///   kMaxIterations or kNumericalError).
/// The Newton systems are solved by eliminating the per-block matrices (a
/// Householder QR of each block's scaled rows, so the normal matrix is never
/// formed) and factoring the small Schur complement on (globals, y); static
/// regularisation plus iterative refinement as in ECOS.
/// A solver object keeps its workspace between calls of the same shape.
class ConeProgramSolver {
 public:
  ConeProgramSolver();
  ~ConeProgramSolver();
  ConeProgramSolver(const ConeProgramSolver&) = delete;
  ConeProgramSolver& operator=(const ConeProgramSolver&) = delete;

  /// Throws std::invalid_argument if the program or options are invalid.
  ConeSolverSummary Solve(const ConeProgram& program, const ConeSolverOptions& options,
                          const ConeWarmStart& warm_start = {});

 private:
  struct Workspace;
  std::unique_ptr<Workspace> ws_;
};

/// Convenience: a one-shot solve.
ConeSolverSummary SolveConeProgram(const ConeProgram& program,
                                   const ConeSolverOptions& options = {},
                                   const ConeWarmStart& warm_start = {});

/// max over the cone pieces of the violation of u in K: max(-u_i) for linear
/// rows, ||u1|| - u0 for each second-order cone (<= 0 means u in K).
double ConeViolation(const Eigen::VectorXd& u, int num_linear, const std::vector<int>& cone_sizes);

}  // namespace bigrasp::gfo
