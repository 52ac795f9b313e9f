#pragma once
// Checks of exact-solver answers that use only the problem data (never the
// solver's own bookkeeping): shared by exact_solver_test.cc and
// solver_stress_test.cc.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "bigrasp/gfo/cone_program.h"
#include "bigrasp/gfo/exact_solver.h"
#include "bigrasp/gfo/grasp_problem.h"

namespace bigrasp::gfo::testing {

struct PhysicalViolation {
  double cone = 0;        ///< max_i (||f_t|| - mu f_n) / max(|w_e|, |f_i|)  (soft: |m| - gamma f_n)
  double wrench = 0;      ///< ||G f + w_e|| / |w_e|
  double torque_map = 0;  ///< max |tau_reported - (J'f + Jr'n m)| / tau_max
  double torque_limit = 0;  ///< max (|tau| / tau_max - 1)
  double phi0 = 0;          ///< max |tau| / tau_max, recomputed
  double phi1 = 0;          ///< ||tau||_2 recomputed (N m)
};

inline PhysicalViolation CheckPhysics(const GraspProblem& pb, const GraspSolution& sol) {
  PhysicalViolation v;
  const double wn = std::max(pb.w_e.norm(), 1e-300);
  Vector6d w = pb.w_e;
  double tau2 = 0;
  for (int i = 0; i < pb.num_contacts(); ++i) {
    const Contact& c = pb.contacts[i];
    const ContactSolution& cs = sol.contacts[i];
    const Eigen::Vector3d n = c.nhat_W.normalized();
    const double fn = n.dot(cs.f_W);
    const double ft = (cs.f_W - fn * n).norm();
    // Rounding in f_i is relative to |f_i|, which exceeds |w_e| for squeezing grasps
    // (f_n ~ |w_e| / mu when mu is small).
    const double fscale = std::max(wn, cs.f_W.norm());
    v.cone = std::max(v.cone, (ft - pb.mu * fn) / fscale);
    v.cone = std::max(v.cone, -fn / fscale);
    w.head<3>() += cs.f_W;
    w.tail<3>() += (c.p_WC - pb.p_WRef).cross(cs.f_W);
    Eigen::VectorXd tau = c.J_WC.transpose() * cs.f_W;
    if (c.soft) {
      w.tail<3>() += n * cs.m_n;
      tau += c.soft->Jr_W.transpose() * (n * cs.m_n);
      v.cone = std::max(v.cone, (std::abs(cs.m_n) - c.soft->gamma_m * fn) / wn);
    } else if (cs.m_n != 0.0) {
      v.cone = std::max(v.cone, std::abs(cs.m_n) / wn);
    }
    v.torque_map =
        std::max(v.torque_map, ((cs.tau - tau).array().abs() / c.tau_max.array()).maxCoeff());
    const double phi = (tau.array().abs() / c.tau_max.array()).maxCoeff();
    v.phi0 = std::max(v.phi0, phi);
    tau2 += tau.squaredNorm();
  }
  v.wrench = w.norm() / wn;
  v.torque_limit = v.phi0 - 1.0;
  v.phi1 = std::sqrt(tau2);
  return v;
}

/// KKT residuals of a cone program answer, computed from the program data.
struct KktViolation {
  double primal = 0;   ///< max(|Ax - b|, |Gx + s - h|)
  double dual = 0;     ///< |Px + A'y + G'z + c|
  double cone = 0;     ///< max violation of s in K, z in K
  double gap = 0;      ///< s'z
  double obj_gap = 0;  ///< |primal objective - dual objective|
};

inline KktViolation CheckKkt(const ConeProgram& pr, const ConeSolverSummary& s) {
  KktViolation k;
  const Eigen::MatrixXd G = pr.DenseG(), P = pr.DenseP();
  double pr_res = (G * s.x + s.s - pr.h).lpNorm<Eigen::Infinity>();
  if (pr.num_equalities() > 0)
    pr_res = std::max(pr_res, (pr.A * s.x - pr.b).lpNorm<Eigen::Infinity>());
  k.primal = pr_res;
  Eigen::VectorXd d = P * s.x + G.transpose() * s.z + pr.c;
  if (pr.num_equalities() > 0) d += pr.A.transpose() * s.y;
  k.dual = d.lpNorm<Eigen::Infinity>();
  k.cone = std::max(ConeViolation(s.s, pr.num_linear, pr.cone_sizes),
                    ConeViolation(s.z, pr.num_linear, pr.cone_sizes));
  k.gap = s.s.dot(s.z);
  const double xpx = s.x.dot(P * s.x);
  const double pobj = 0.5 * xpx + pr.c.dot(s.x);
  // Lagrange dual of the standard form: -b'y - h'z - x'Px/2.
  double dobj = -pr.h.dot(s.z) - 0.5 * xpx;
  if (pr.num_equalities() > 0) dobj -= pr.b.dot(s.y);
  k.obj_gap = std::abs(pobj - dobj);
  return k;
}

/// Verifies a no-equilibrium certificate y (physical units): y'w_e > 0 and, for
/// every contact, y'(G_i f + n m) >= 0 for all admissible (f, m). Returns the
/// worst violation of the dual-cone conditions relative to |y| (<= 0: valid),
/// and writes y'w_e.
inline double CheckNoEquilibriumCertificate(const GraspProblem& pb, const Vector6d& y, double* yw) {
  *yw = y.dot(pb.w_e);
  double worst = -1e300;
  const double yn = std::max(y.norm(), 1e-300);
  for (const Contact& c : pb.contacts) {
    const Eigen::Vector3d n = c.nhat_W.normalized();
    const Eigen::Vector3d r = c.p_WC - pb.p_WRef;
    // y'(f; r x f) = (y_f + y_m x r) . f  =: v . f
    Eigen::Vector3d v = y.head<3>() + y.tail<3>().cross(r);
    if (c.soft) v -= c.soft->gamma_m * std::abs(n.dot(y.tail<3>())) * n;  // worst moment sign
    const double vn = v.dot(n);
    const double vt = (v - vn * n).norm();
    // Dual of the Coulomb cone: v.n >= mu ||v_t||; mu = 0: v.n >= 0.
    worst = std::max(worst, (pb.mu * vt - vn) / yn);
  }
  return worst;
}

}  // namespace bigrasp::gfo::testing
