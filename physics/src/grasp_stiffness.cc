#include "bigrasp/physics/grasp_stiffness.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/kinematics.h"
#include "bigrasp/physics/validator.h"

namespace bigrasp::physics {
namespace {

constexpr double kJacobianStep = 1e-6;  // rad (see CheckGraspStiffness)

// Jacobian of the material point p_L of `link` at joint positions q.
Eigen::Matrix3Xd JacobianAt(ArticulatedBody& body, const Eigen::VectorXd& q, int link,
                            const Eigen::Vector3d& p_L, const std::vector<int>& dofs) {
  body.SetJointPositions(q);
  return PointJacobian(body, link, body.X_WL(link) * p_L, dofs);
}

}  // namespace

StiffnessCheck CheckGraspStiffness(const HoldScene& scene, const gfo::GraspSolution& plan) {
  if (plan.contacts.size() != scene.contacts.size()) {
    throw std::invalid_argument("CheckGraspStiffness: the plan has " +
                                std::to_string(plan.contacts.size()) + " contacts, the scene " +
                                std::to_string(scene.contacts.size()));
  }
  StiffnessCheck check;
  for (size_t i = 0; i < scene.contacts.size(); ++i) {
    const HoldContact& contact = scene.contacts[i];
    const HoldHand& hand = scene.hands[contact.hand];
    ArticulatedBody& body = *hand.body;
    const Eigen::Vector3d& f_W = plan.contacts[i].f_W;
    const int m = static_cast<int>(contact.dofs.size());

    body.SetJointPositions(hand.q0);
    const Eigen::Vector3d p_L = body.X_WL(contact.link).inverse() * scene.problem.contacts[i].p_WC;
    const Eigen::Matrix3Xd J = PointJacobian(body, contact.link, body.X_WL(contact.link) * p_L,
                                             contact.dofs);
    // H(:, l) = d(J' f) / dq_l, central differences.
    Eigen::MatrixXd H(m, m);
    for (int l = 0; l < m; ++l) {
      Eigen::VectorXd q = hand.q0;
      q[contact.dofs[l]] += kJacobianStep;
      const Eigen::VectorXd plus =
          JacobianAt(body, q, contact.link, p_L, contact.dofs).transpose() * f_W;
      q[contact.dofs[l]] -= 2 * kJacobianStep;
      const Eigen::VectorXd minus =
          JacobianAt(body, q, contact.link, p_L, contact.dofs).transpose() * f_W;
      H.col(l) = (plus - minus) / (2 * kJacobianStep);
    }
    body.SetJointPositions(hand.q0);
    const Eigen::MatrixXd H_sym = 0.5 * (H + H.transpose());

    FingerStiffness finger;
    finger.hand = scene.problem.contacts[i].hand;
    finger.finger = scene.problem.contacts[i].finger;
    // Null space of J: the right singular vectors beyond its rank.
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(J), Eigen::ComputeFullV);
    const double tol = 1e-9 * std::max(1e-12, svd.singularValues().maxCoeff());
    int rank = 0;
    for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k)
      rank += svd.singularValues()[k] > tol ? 1 : 0;
    if (rank < m) {
      const Eigen::MatrixXd N = svd.matrixV().rightCols(m - rank);
      const Eigen::MatrixXd reduced = N.transpose() * H_sym * N;
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(reduced);
      finger.critical_kp = -eig.eigenvalues().minCoeff();
    }
    check.critical_kp = std::max(check.critical_kp, finger.critical_kp);
    check.fingers.push_back(finger);
  }
  return check;
}

bool StiffnessRule::IsValid(std::string* why) const {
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
  return std::max(nominal_kp, safety_factor * check.critical_kp);
}

}  // namespace bigrasp::physics
