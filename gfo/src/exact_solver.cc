#include "bigrasp/gfo/exact_solver.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace bigrasp::gfo {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

enum class ProgramKind { kLinf, kL2, kCapacity };

// Orthonormal tangents of a unit normal: t1 = unit(n x e_k), e_k the axis of
// n's smallest |component| (never nearly parallel to n), t2 = n x t1.
void Tangents(const Eigen::Vector3d& n, Eigen::Vector3d* t1, Eigen::Vector3d* t2) {
  int k = 0;
  n.cwiseAbs().minCoeff(&k);
  *t1 = n.cross(Eigen::Vector3d::Unit(k)).normalized();
  *t2 = n.cross(*t1);
}

// How one contact's block variables map to its force and moment.
struct ContactMap {
  int nvar = 0;       // block size
  bool ray = false;   // mu = 0: x_0 = f_n, f = f_n n
  bool soft = false;  // last variable is the normalised moment about n
  Eigen::Vector3d n, t1, t2;
};

struct Scales {
  double F = 1.0;  // force (N)
  double L = 1.0;  // length (m)
  double T = 1.0;  // torque unit of the l2 program (N m)
};

Scales MakeScales(const GraspProblem& pb) {
  Scales sc;
  double L = 0;
  for (const Contact& c : pb.contacts) L = std::max(L, (c.p_WC - pb.p_WRef).norm());
  sc.L = L > 0 ? L : 1.0;
  const double F = std::max(pb.w_e.head<3>().norm(), pb.w_e.tail<3>().norm() / sc.L);
  sc.F = F > 0 ? F : 1.0;
  double T = 0;
  for (const Contact& c : pb.contacts) T = std::max(T, c.tau_max.maxCoeff());
  sc.T = T > 0 ? T : 1.0;
  return sc;
}

std::vector<ContactMap> MakeMaps(const GraspProblem& pb) {
  std::vector<ContactMap> maps(pb.contacts.size());
  for (size_t i = 0; i < maps.size(); ++i) {
    const Contact& c = pb.contacts[i];
    ContactMap& m = maps[i];
    m.ray = pb.planning_mu() == 0.0;
    m.soft = c.soft.has_value();
    m.nvar = (m.ray ? 1 : 3) + (m.soft ? 1 : 0);
    m.n = c.nhat_W.normalized();
    Tangents(m.n, &m.t1, &m.t2);
  }
  return maps;
}

// Normalised torque row of joint k of contact i over the block variables:
// tau_ik / scale = row . x_i.
Eigen::Matrix<double, 1, kMaxConeBlockSize> TorqueRow(const Contact& c, const ContactMap& m,
                                                      const Scales& sc, int k, double scale) {
  Eigen::Matrix<double, 1, kMaxConeBlockSize> row =
      Eigen::Matrix<double, 1, kMaxConeBlockSize>::Zero();
  const Eigen::Vector3d Jk = c.J_WC.col(k);
  if (m.ray) {
    row(0) = Jk.dot(m.n);
  } else {
    row.head<3>() = Jk.transpose();
  }
  if (m.soft) row(m.nvar - 1) = sc.L * c.soft->Jr_W.col(k).dot(m.n);
  return row * (sc.F / scale);
}

// Builds the normalised program of docs/maths.md.
ConeProgram BuildProgram(const GraspProblem& pb, const std::vector<ContactMap>& maps,
                         const Scales& sc, ProgramKind kind, double l2_limit_factor) {
  const int nc = pb.num_contacts();
  const bool global = kind != ProgramKind::kL2;  // t (linf) or sigma (capacity)
  ConeProgram pr;
  pr.num_globals = global ? 1 : 0;
  int nbv = 0, nlin = 0, ncone = 0;
  for (int i = 0; i < nc; ++i) {
    pr.block_sizes.push_back(maps[i].nvar);
    nbv += maps[i].nvar;
    // The ray's f_n >= 0 row also carries a minimum normal force; a cone contact needs its own.
    const bool normal_row = maps[i].ray || pb.min_normal_force_N > 0.0;
    nlin += 2 * pb.contacts[i].num_joints() + (maps[i].soft ? 2 : 0) + (normal_row ? 1 : 0);
    if (!maps[i].ray) ++ncone;
  }
  if (kind == ProgramKind::kCapacity) ++nlin;  // sigma >= 0
  const int n = nbv + pr.num_globals;
  const int m = nlin + 3 * ncone;
  pr.c = Eigen::VectorXd::Zero(n);
  if (kind == ProgramKind::kLinf) pr.c[nbv] = 1.0;
  if (kind == ProgramKind::kCapacity) pr.c[nbv] = -1.0;
  pr.num_linear = nlin;
  pr.cone_sizes.assign(ncone, 3);
  pr.row_block.assign(m, -1);
  pr.G_block = decltype(pr.G_block)::Zero(m, kMaxConeBlockSize);
  pr.G_global = Eigen::MatrixXd::Zero(m, pr.num_globals);
  pr.h = Eigen::VectorXd::Zero(m);
  // Equalities: normalised grasp matrix, D G f / F = -D w_e / F with D = diag(I, I/L).
  pr.A = Eigen::MatrixXd::Zero(6, n);
  Vector6d w_hat;
  w_hat << pb.w_e.head<3>() / sc.F, pb.w_e.tail<3>() / (sc.F * sc.L);
  if (kind == ProgramKind::kCapacity) {
    pr.b = Eigen::VectorXd::Zero(6);
    pr.A.col(nbv) = w_hat;
  } else {
    pr.b = -w_hat;
  }
  if (kind == ProgramKind::kL2) pr.P_blocks.resize(nc);
  int r = 0, o = 0;
  for (int i = 0; i < nc; ++i) {
    const Contact& c = pb.contacts[i];
    const ContactMap& mp = maps[i];
    const Eigen::Vector3d rho = (c.p_WC - pb.p_WRef) / sc.L;
    if (mp.ray) {
      pr.A.block<3, 1>(0, o) = mp.n;
      pr.A.block<3, 1>(3, o) = rho.cross(mp.n);
    } else {
      pr.A.block<3, 3>(0, o).setIdentity();
      pr.A.block<3, 3>(3, o) = Skew(rho);
    }
    if (mp.soft) pr.A.block<3, 1>(3, o + mp.nvar - 1) = mp.n;
    const int nj = c.num_joints();
    if (kind == ProgramKind::kL2) pr.P_blocks[i] = Eigen::MatrixXd::Zero(mp.nvar, mp.nvar);
    for (int k = 0; k < nj; ++k) {
      const double scale = kind == ProgramKind::kL2 ? sc.T : c.tau_max[k];
      const auto row = TorqueRow(c, mp, sc, k, scale);
      for (double sgn : {1.0, -1.0}) {
        pr.G_block.row(r) = sgn * row;
        pr.row_block[r] = i;
        if (kind == ProgramKind::kLinf) pr.G_global(r, 0) = -1.0;
        if (kind == ProgramKind::kL2) pr.h[r] = c.tau_max[k] * l2_limit_factor / sc.T;
        if (kind == ProgramKind::kCapacity) pr.h[r] = 1.0;
        ++r;
      }
      if (kind == ProgramKind::kL2) {
        const auto rv = row.head(mp.nvar);
        pr.P_blocks[i] += 2.0 * rv.transpose() * rv;
      }
    }
    if (mp.soft) {
      // +-m - (gamma / L) n'f <= 0
      const double g = c.soft->gamma_m / sc.L;
      Eigen::Matrix<double, 1, kMaxConeBlockSize> fn =
          Eigen::Matrix<double, 1, kMaxConeBlockSize>::Zero();
      if (mp.ray)
        fn(0) = 1.0;
      else
        fn.head<3>() = mp.n.transpose();
      for (double sgn : {1.0, -1.0}) {
        pr.G_block.row(r) = -g * fn;
        pr.G_block(r, mp.nvar - 1) = sgn;
        pr.row_block[r] = i;
        ++r;
      }
    }
    // f_n >= f_min: -n'f <= -f_min / F.
    if (mp.ray) {
      pr.G_block(r, 0) = -1.0;
      if (pb.min_normal_force_N > 0.0) pr.h[r] = -pb.min_normal_force_N / sc.F;
      pr.row_block[r] = i;
      ++r;
    } else if (pb.min_normal_force_N > 0.0) {
      pr.G_block.row(r).head<3>() = -mp.n.transpose();
      pr.h[r] = -pb.min_normal_force_N / sc.F;
      pr.row_block[r] = i;
      ++r;
    }
    o += mp.nvar;
  }
  if (kind == ProgramKind::kCapacity) {
    pr.G_global(r, 0) = -1.0;  // sigma >= 0
    ++r;
  }
  // Cones: s = c (mu n'f, t1'f, t2'f) = -G x with c = max(1, 0.1 / mu). The
  // solver bounds the residual of these rows by r ~ 1e-9 (absolute, normalised),
  // which bounds the pull f_n >= -r / (c mu) and ||f_t|| - mu f_n <= r / c. With
  // c = 1 a thin cone (mu = 1e-4) would admit a pulling finger f_n = -1e-5 |w_e|;
  // c = 0.1 / mu keeps f_n >= -10 r (the 1e-8 of the tests) for every mu < 0.1.
  // (A scaling of a whole cone leaves the scaled Newton systems W^-1 G unchanged;
  // for mu >= 0.1, c = 1 and the program is the plain one.)
  // The cones are those of the planning coefficient mu (1 - friction_margin).
  const double mu = pb.planning_mu();
  const double cone_scale = mu < 0.1 ? 0.1 / mu : 1.0;
  for (int i = 0; i < nc; ++i) {
    const ContactMap& mp = maps[i];
    if (!mp.ray) {
      pr.G_block.row(r).head<3>() = -(mu * cone_scale) * mp.n.transpose();
      pr.G_block.row(r + 1).head<3>() = -cone_scale * mp.t1.transpose();
      pr.G_block.row(r + 2).head<3>() = -cone_scale * mp.t2.transpose();
      for (int j = 0; j < 3; ++j) pr.row_block[r + j] = i;
      r += 3;
    }
  }
  return pr;
}

// Forces, moments and torques of the block variables x (normalised).
void FillContacts(const GraspProblem& pb, const std::vector<ContactMap>& maps, const Scales& sc,
                  const Eigen::VectorXd& x, GraspSolution* sol) {
  sol->contacts.resize(pb.contacts.size());
  int o = 0;
  for (size_t i = 0; i < maps.size(); ++i) {
    const Contact& c = pb.contacts[i];
    const ContactMap& mp = maps[i];
    ContactSolution& cs = sol->contacts[i];
    cs.f_W = mp.ray ? Eigen::Vector3d(sc.F * x[o] * mp.n) : Eigen::Vector3d(sc.F * x.segment<3>(o));
    cs.m_n = mp.soft ? sc.F * sc.L * x[o + mp.nvar - 1] : 0.0;
    cs.tau = c.J_WC.transpose() * cs.f_W;
    if (mp.soft) cs.tau += c.soft->Jr_W.transpose() * (mp.n * cs.m_n);
    o += mp.nvar;
  }
}

double Phi0(const GraspProblem& pb, const GraspSolution& sol) {
  double phi = 0;
  for (size_t i = 0; i < pb.contacts.size(); ++i)
    phi = std::max(phi,
                   (sol.contacts[i].tau.array().abs() / pb.contacts[i].tau_max.array()).maxCoeff());
  return phi;
}

ConeSolverOptions ConeOptions(const SolveOptions& o) {
  ConeSolverOptions c;
  c.feasibility_tolerance = o.tolerance;
  // The dual residual only enters the optimality proof (objective error ~ dres x
  // |x|); 10x looser keeps out of the last, ill-conditioned iterations.
  c.dual_feasibility_tolerance = 10 * o.tolerance;
  // Residuals to `tolerance` (the wrench residual target); the gap to 10x that:
  // still 100x below the 1e-6 relative optimality target, and out of the last
  // iterations where the Newton systems lose accuracy (gap ~1e-10).
  c.absolute_gap_tolerance = 10 * o.tolerance;
  c.relative_gap_tolerance = 10 * o.tolerance;
  c.max_iterations = o.max_iterations;
  return c;
}

// Warm start of the block variables from a previous answer with the same contacts.
bool WarmBlocks(const GraspProblem& pb, const std::vector<ContactMap>& maps, const Scales& sc,
                const GraspSolution* warm, int n, Eigen::VectorXd* x) {
  if (warm == nullptr || warm->contacts.size() != pb.contacts.size()) return false;
  x->setZero(n);
  int o = 0;
  for (size_t i = 0; i < maps.size(); ++i) {
    const ContactMap& mp = maps[i];
    const ContactSolution& cs = warm->contacts[i];
    if (!cs.f_W.allFinite() || !std::isfinite(cs.m_n)) return false;
    if (mp.ray)
      (*x)[o] = mp.n.dot(cs.f_W) / sc.F;
    else
      x->segment<3>(o) = cs.f_W / sc.F;
    if (mp.soft) (*x)[o + mp.nvar - 1] = cs.m_n / (sc.F * sc.L);
    o += mp.nvar;
  }
  return true;
}

void CopyResiduals(const ConeSolverSummary& s, GraspSolution* sol) {
  sol->duality_gap = std::abs(s.gap);
  sol->primal_residual = s.primal_residual;
  sol->dual_residual = s.dual_residual;
}

// Removes dependent equality rows (a grasp matrix of rank < 6: e.g. two
// contacts cannot produce a moment about the line through them). A = U L U' is
// the eigendecomposition of A A'; rows become U_r' A for the eigenvalues above
// a relative threshold. When b has a part outside range(A), writes a certificate
// y = -U_perp U_perp' b (A'y = 0 to rounding, b'y < 0, with z = 0) and returns
// false. *basis receives U_r (6 x r), which maps reduced multipliers back.
bool ReduceEqualities(ConeProgram* pr, Eigen::MatrixXd* basis, Eigen::VectorXd* certificate) {
  const Eigen::MatrixXd AAt = pr->A * pr->A.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(AAt);
  const Eigen::VectorXd& lam = eig.eigenvalues();  // ascending
  const double lmax = std::max(lam.maxCoeff(), 1e-300);
  int r0 = 0;
  // Eigenvalues of A A' at the rounding level (~1e-16 lmax) are zero; 1e-12 (singular
  // values below 1e-6 x max) leaves a margin.
  while (r0 < lam.size() && lam[r0] <= 1e-12 * lmax) ++r0;
  if (r0 == 0) {
    *basis = Eigen::MatrixXd::Identity(pr->A.rows(), pr->A.rows());
    return true;
  }
  const Eigen::MatrixXd Uperp = eig.eigenvectors().leftCols(r0);
  const Eigen::MatrixXd Ur = eig.eigenvectors().rightCols(lam.size() - r0);
  const Eigen::VectorXd bperp = Uperp.transpose() * pr->b;
  if (bperp.norm() > 1e-9 * std::max(1.0, pr->b.norm())) {
    *certificate = -(Uperp * bperp);
    return false;
  }
  pr->b = Ur.transpose() * pr->b;
  pr->A = Ur.transpose() * pr->A;
  *basis = Ur;
  return true;
}

ConeProgramSolver& ThreadSolver() {
  thread_local ConeProgramSolver solver;
  return solver;
}

}  // namespace

GraspSolution SolveExact(const GraspProblem& problem, const SolveOptions& options) {
  return SolveExact(problem, options, nullptr);
}

GraspSolution SolveExact(const GraspProblem& pb, const SolveOptions& options,
                         ExactSolveDetails* details) {
  // An invalid problem (e.g. tau_max shorter than J's columns) would index out of range.
  std::string why;
  if (!pb.IsValid(&why)) throw std::invalid_argument(why);
  GraspSolution sol;
  sol.method = Method::kExact;
  sol.cost = options.cost;
  const Scales sc = MakeScales(pb);
  const std::vector<ContactMap> maps = MakeMaps(pb);
  const ConeSolverOptions copt = ConeOptions(options);
  ConeProgram linf = BuildProgram(pb, maps, sc, ProgramKind::kLinf, 1.0);
  const int nbv = linf.num_block_vars();

  ConeWarmStart ws;
  if (WarmBlocks(pb, maps, sc, options.warm_start, linf.num_vars(), &ws.x)) {
    // t: the largest normalised torque of the warm forces.
    Eigen::VectorXd gx = linf.DenseG() * ws.x;
    double t = 0;
    for (int r = 0; r < linf.num_linear; ++r)
      if (linf.G_global(r, 0) != 0) t = std::max(t, gx[r]);
    ws.x[nbv] = t;
  }
  Eigen::MatrixXd basis;
  Eigen::VectorXd y_rank;
  if (!ReduceEqualities(&linf, &basis, &y_rank)) {
    // b outside range(A): no forces at all (in cones or not) balance w_e.
    sol.status = SolveStatus::kInfeasible;
    sol.reason = InfeasibleReason::kNoEquilibrium;
    sol.message = "the contacts cannot produce the required wrench (rank-deficient grasp matrix)";
    if (details != nullptr) {
      details->linf_program = linf;
      details->force_scale_N = sc.F;
      details->length_scale_m = sc.L;
      details->has_certificate = true;
      Vector6d y;
      y << y_rank.head<3>(), y_rank.tail<3>() / sc.L;
      const double yw = y.dot(pb.w_e);
      details->no_equilibrium_y = yw > 0 ? Eigen::Matrix<double, 6, 1>(y / yw) : y;
    }
    return sol;
  }
  ConeProgramSolver& solver = ThreadSolver();
  const ConeSolverSummary lsum = solver.Solve(linf, copt, ws);
  sol.iterations = lsum.iterations;
  CopyResiduals(lsum, &sol);
  if (details != nullptr) {
    details->linf_program = linf;
    details->linf = lsum;
    details->force_scale_N = sc.F;
    details->length_scale_m = sc.L;
    details->torque_scale = sc.T;
  }
  std::ostringstream msg;
  if (lsum.status == ConeStatus::kPrimalInfeasible) {
    sol.status = SolveStatus::kInfeasible;
    sol.reason = InfeasibleReason::kNoEquilibrium;
    sol.message =
        "no friction-respecting contact forces balance the wrench (verified certificate, "
        "residual " +
        std::to_string(lsum.certificate_residual) + ")";
    if (details != nullptr) {
      details->has_certificate = true;
      const Eigen::VectorXd y6 = basis * lsum.y;  // back to the 6 wrench rows
      Vector6d y;
      y << y6.head<3>(), y6.tail<3>() / sc.L;  // D y_hat
      const double yw = y.dot(pb.w_e);
      details->no_equilibrium_y = yw > 0 ? Eigen::Matrix<double, 6, 1>(y / yw) : y;
    }
    return sol;
  }
  if (lsum.status != ConeStatus::kOptimal) {
    sol.status = SolveStatus::kNumericalError;
    msg << "linf cone program: " << lsum.BriefReport();
    sol.message = msg.str();
    return sol;
  }
  FillContacts(pb, maps, sc, lsum.x, &sol);
  const double t_star = lsum.x[nbv];
  const double feas_slack = 10 * options.tolerance;  // t* within the solver's accuracy of 1
  if (t_star > 1.0 + feas_slack) {
    sol.status = SolveStatus::kInfeasible;
    sol.reason = InfeasibleReason::kTorqueLimits;
    sol.phi0 = t_star;
    msg << "equilibrium needs Phi_0 = " << t_star << " > 1 (torque limits too low)";
    sol.message = msg.str();
    return sol;
  }
  if (options.cost == Cost::kLinf) {
    sol.status = SolveStatus::kOptimal;
    sol.phi0 = Phi0(pb, sol);
    sol.objective = sol.phi0;
    return sol;
  }
  // l2: min sum tau^2 within the limits (feasible: the linf optimum satisfies them).
  ConeProgram l2 = BuildProgram(pb, maps, sc, ProgramKind::kL2, std::max(1.0, t_star));
  ReduceEqualities(&l2, &basis, &y_rank);  // consistent: linf found a solution
  ConeWarmStart ws2;
  WarmBlocks(pb, maps, sc, options.warm_start, l2.num_vars(), &ws2.x);
  const ConeSolverSummary qsum = solver.Solve(l2, copt, ws2);
  sol.iterations += qsum.iterations;
  CopyResiduals(qsum, &sol);
  if (details != nullptr) {
    details->l2_program = l2;
    details->l2 = qsum;
    details->solved_l2 = true;
  }
  if (qsum.status != ConeStatus::kOptimal) {
    sol.status = SolveStatus::kNumericalError;
    msg << "l2 cone program (after linf Phi_0 = " << t_star << "): " << qsum.BriefReport();
    sol.message = msg.str();
    return sol;
  }
  FillContacts(pb, maps, sc, qsum.x, &sol);
  sol.status = SolveStatus::kOptimal;
  sol.phi0 = Phi0(pb, sol);
  double tau2 = 0;
  for (const ContactSolution& cs : sol.contacts) tau2 += cs.tau.squaredNorm();
  sol.objective = std::sqrt(tau2);
  return sol;
}

CapacityResult ComputeCapacity(const GraspProblem& pb, const SolveOptions& options) {
  std::string why;
  if (!pb.IsValid(&why)) throw std::invalid_argument(why);
  CapacityResult res;
  if (pb.w_e.isZero(0.0)) {
    res.status = SolveStatus::kOptimal;
    res.capacity = kInf;
    res.message = "w_e = 0: every multiple of a zero load is held";
    return res;
  }
  const Scales sc = MakeScales(pb);
  const std::vector<ContactMap> maps = MakeMaps(pb);
  ConeProgram pr = BuildProgram(pb, maps, sc, ProgramKind::kCapacity, 1.0);
  Eigen::MatrixXd basis;
  Eigen::VectorXd y_rank;
  ReduceEqualities(&pr, &basis, &y_rank);  // b = 0: always consistent
  const ConeSolverSummary sum = ThreadSolver().Solve(pr, ConeOptions(options));
  res.iterations = sum.iterations;
  switch (sum.status) {
    case ConeStatus::kOptimal:
      res.status = SolveStatus::kOptimal;
      res.capacity = std::max(0.0, sum.x[pr.num_block_vars()]);
      break;
    case ConeStatus::kPrimalInfeasible:
      // Only the robust constraints can make s = 0 infeasible: the torques that the minimum
      // normal force needs exceed the limits, or the narrowed cones admit no internal forces.
      res.status = SolveStatus::kInfeasible;
      res.capacity = 0.0;
      res.message = "no load can be held: the robust constraints alone exceed the limits";
      break;
    case ConeStatus::kDualInfeasible:
      res.status = SolveStatus::kOptimal;
      res.capacity = kInf;
      res.message =
          "unbounded: forces with zero joint torque hold any multiple of w_e (verified ray)";
      break;
    default:
      res.status = SolveStatus::kNumericalError;
      res.capacity = std::numeric_limits<double>::quiet_NaN();
      res.message = "capacity cone program: " + sum.BriefReport();
      break;
  }
  return res;
}

}  // namespace bigrasp::gfo
