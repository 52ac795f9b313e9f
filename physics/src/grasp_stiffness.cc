#include "bigrasp/physics/grasp_stiffness.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "bigrasp/gfo/grasp_problem.h"
#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/kinematics.h"
#include "bigrasp/physics/object_model.h"
#include "bigrasp/physics/validator.h"

namespace bigrasp::physics {
namespace {

constexpr double kJacobianStep = 1e-6;  // rad (see CheckGraspStiffness)
// The stiffest joint the deflection term asks for, relative to the buckling term's Kp: a grasp
// that needs more to stay within its deflection is given this, and its hold judges it.
constexpr double kMaxDeflectionKpFactor = 100.0;

// d(J' f) / dq of the material point p_L of `link` (m x m, symmetrised), at the hand's q0.
Eigen::MatrixXd ForceHessian(ArticulatedBody& body, const Eigen::VectorXd& q0, int link,
                             const Eigen::Vector3d& p_L, const std::vector<int>& dofs,
                             const Eigen::Vector3d& f_W) {
  const int m = static_cast<int>(dofs.size());
  Eigen::MatrixXd H(m, m);
  for (int l = 0; l < m; ++l) {
    Eigen::VectorXd q = q0;
    q[dofs[l]] += kJacobianStep;
    body.SetJointPositions(q);
    const Eigen::VectorXd plus =
        PointJacobian(body, link, body.X_WL(link) * p_L, dofs).transpose() * f_W;
    q[dofs[l]] -= 2 * kJacobianStep;
    body.SetJointPositions(q);
    const Eigen::VectorXd minus =
        PointJacobian(body, link, body.X_WL(link) * p_L, dofs).transpose() * f_W;
    H.col(l) = (plus - minus) / (2 * kJacobianStep);
  }
  body.SetJointPositions(q0);
  return 0.5 * (H + H.transpose());
}

}  // namespace

StiffnessCheck CheckGraspStiffness(const HoldScene& scene, const gfo::GraspSolution& plan) {
  if (plan.contacts.size() != scene.contacts.size()) {
    throw std::invalid_argument("CheckGraspStiffness: the plan has " +
                                std::to_string(plan.contacts.size()) + " contacts, the scene " +
                                std::to_string(scene.contacts.size()));
  }
  // Coordinates: the object's [dp; dtheta] (6), then every hand's dofs in order.
  std::vector<int> offset(scene.hands.size());
  int n = 6;
  for (size_t h = 0; h < scene.hands.size(); ++h) {
    offset[h] = n;
    n += static_cast<int>(scene.hands[h].q0.size());
  }
  double largest = 0.0;
  Eigen::Vector3d f_sum_W = Eigen::Vector3d::Zero();
  for (const gfo::ContactSolution& c : plan.contacts) {
    largest = std::max(largest, c.f_W.norm());
    f_sum_W += c.f_W;
  }
  const Eigen::Vector3d p_WCom = scene.X_WO * scene.object->p_OCom();

  StiffnessCheck check;
  check.planned_load_N = f_sum_W.norm();
  std::vector<Eigen::MatrixXd> rows;  // constraint Jacobian rows of each loaded contact
  Eigen::MatrixXd K_geo = Eigen::MatrixXd::Zero(n, n);
  for (size_t i = 0; i < scene.contacts.size(); ++i) {
    const Eigen::Vector3d& f_W = plan.contacts[i].f_W;
    if (!(f_W.norm() > 1e-6 * largest)) continue;
    const HoldContact& contact = scene.contacts[i];
    const HoldHand& hand = scene.hands[contact.hand];
    ArticulatedBody& body = *hand.body;
    body.SetJointPositions(hand.q0);
    const Eigen::Vector3d& p_WC = scene.problem.contacts[i].p_WC;
    const Eigen::Vector3d p_L = body.X_WL(contact.link).inverse() * p_WC;
    const Eigen::Matrix3Xd J = PointJacobian(body, contact.link, p_WC, contact.dofs);
    const Eigen::MatrixXd H = ForceHessian(body, hand.q0, contact.link, p_L, contact.dofs, f_W);

    const Eigen::Vector3d r = p_WC - p_WCom;
    Eigen::MatrixXd row = Eigen::MatrixXd::Zero(3, n);
    row.block<3, 3>(0, 0) = -Eigen::Matrix3d::Identity();
    row.block<3, 3>(0, 3) = gfo::Skew(r);
    for (size_t k = 0; k < contact.dofs.size(); ++k) {
      const int a = offset[contact.hand] + contact.dofs[k];
      row.col(a) += J.col(static_cast<Eigen::Index>(k));
      for (size_t l = 0; l < contact.dofs.size(); ++l)
        K_geo(a, offset[contact.hand] + contact.dofs[l]) += H(k, l);
    }
    const Eigen::Matrix3d fr = f_W * r.transpose();
    K_geo.block<3, 3>(3, 3) +=
        f_W.dot(r) * Eigen::Matrix3d::Identity() - 0.5 * (fr + fr.transpose());
    rows.push_back(row);
    ++check.loaded_contacts;
  }
  if (rows.empty()) return check;
  Eigen::MatrixXd A(3 * rows.size(), n);
  for (size_t k = 0; k < rows.size(); ++k) A.middleRows(3 * k, 3) = rows[k];
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const double tol = 1e-9 * std::max(1e-12, svd.singularValues().maxCoeff());
  int rank = 0;
  for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k)
    rank += svd.singularValues()[k] > tol ? 1 : 0;
  check.free_motions = n - rank;
  if (check.free_motions == 0) return check;
  const Eigen::MatrixXd N = svd.matrixV().rightCols(check.free_motions);
  // Joint stiffness acts on the joints only: B = N' D N. Motions that keep every contact without
  // moving a joint (an object turning about the line through two point contacts) are not
  // resisted by Kp at all; they are left out, as they cannot set a critical Kp.
  const Eigen::MatrixXd B = N.bottomRows(n - 6).transpose() * N.bottomRows(n - 6);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> joints(B);
  const double b_max = std::max(1e-300, joints.eigenvalues().maxCoeff());
  std::vector<int> moving;
  for (Eigen::Index k = 0; k < joints.eigenvalues().size(); ++k)
    if (joints.eigenvalues()[k] > 1e-9 * b_max) moving.push_back(static_cast<int>(k));
  if (moving.empty()) return check;
  Eigen::MatrixXd V(N.cols(), moving.size());
  for (size_t k = 0; k < moving.size(); ++k) V.col(k) = joints.eigenvectors().col(moving[k]);
  const Eigen::MatrixXd N_moving = N * V;
  const Eigen::MatrixXd B_moving = V.transpose() * B * V;
  const Eigen::MatrixXd minus_A = -(N_moving.transpose() * K_geo * N_moving);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(
      0.5 * (minus_A + minus_A.transpose()), 0.5 * (B_moving + B_moving.transpose()));
  check.critical_kp = eig.info() == Eigen::Success ? std::max(0.0, eig.eigenvalues().maxCoeff())
                                                   : std::numeric_limits<double>::quiet_NaN();
  check.object_motion = N_moving.topRows(6);
  check.joint_metric = 0.5 * (B_moving + B_moving.transpose());
  check.geometric = -0.5 * (minus_A + minus_A.transpose());
  return check;
}

double StiffnessCheck::Deflection(double kp, const Eigen::Vector3d& force_W) const {
  if (object_motion.cols() == 0) return 0.0;
  if (!(kp > critical_kp)) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd K = kp * joint_metric + geometric;
  gfo::Vector6d w = gfo::Vector6d::Zero();
  w.head<3>() = force_W;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(K);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive())
    return std::numeric_limits<double>::infinity();
  const Eigen::VectorXd y = ldlt.solve(object_motion.transpose() * w);
  return (object_motion * y).head<3>().norm();
}

bool StiffnessRule::IsValid(std::string* why) const {
  if (!(unplanned_load_fraction >= 0.0 && std::isfinite(unplanned_load_fraction))) {
    if (why != nullptr) *why = "unplanned_load_fraction: must be finite and >= 0";
    return false;
  }
  if (!(max_unplanned_deflection_m > 0.0)) {
    if (why != nullptr) *why = "max_unplanned_deflection_m: must be > 0 (m; +inf: not used)";
    return false;
  }
  if (!(nominal_kp >= 0.0 && std::isfinite(nominal_kp))) {
    if (why != nullptr) *why = "nominal_kp: must be finite and >= 0 (N m/rad)";
    return false;
  }
  if (!(safety_factor >= 1.0 && std::isfinite(safety_factor))) {
    if (why != nullptr) *why = "safety_factor: must be finite and >= 1";
    return false;
  }
  return true;
}

double StiffnessRule::Kp(const StiffnessCheck& check) const {
  if (!std::isfinite(check.critical_kp)) return nominal_kp;
  const double buckling_kp = std::max(nominal_kp, safety_factor * check.critical_kp);
  if (std::isinf(max_unplanned_deflection_m) || unplanned_load_fraction == 0.0) return buckling_kp;
  const double force_N = unplanned_load_fraction * check.planned_load_N;
  auto deflects_too_far = [&](double kp) {
    for (int axis = 0; axis < 3; ++axis) {
      if (!(check.Deflection(kp, force_N * Eigen::Vector3d::Unit(axis)) <=
            max_unplanned_deflection_m))
        return true;
    }
    return false;
  };
  if (!deflects_too_far(buckling_kp)) return buckling_kp;
  // The deflection falls as 1/Kp once Kp dominates the geometric stiffness: bracket by
  // doubling, then bisect to 1e-6 of the bracket.
  const double max_kp = kMaxDeflectionKpFactor * std::max(buckling_kp, 1e-3);
  double lo = buckling_kp;
  double hi = std::max(2.0 * lo, 1e-3);
  while (deflects_too_far(hi)) {
    lo = hi;
    hi *= 2.0;
    if (hi > max_kp) return max_kp;
  }
  while (hi - lo > 1e-6 * hi) {
    const double mid = 0.5 * (lo + hi);
    (deflects_too_far(mid) ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace bigrasp::physics
