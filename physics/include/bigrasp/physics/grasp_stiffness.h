#pragma once
// The joint stiffness a planned grasp needs: the contact forces' geometric stiffness against the
// impedance controller's joint stiffness.

#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_solver.h"

namespace bigrasp::physics {

struct HoldScene;

/// The linearised stiffness of one finger under its planned contact force.
///
/// A finger that presses with the constant world force f at a point of its last link feels,
/// when its joints move by dq with the contact point held, the joint torque change
/// -(Kp I + H) dq, with H_kl = f . d^2 p / dq_k dq_l (the Hessian of the contact point's
/// position, contracted with f: the geometric stiffness, symmetric, linear in f). The contact
/// holds three of the finger's m joint directions; along the other m - 3 (the null space N of
/// the contact Jacobian J) only Kp I + N' H N resists, so the finger buckles when
/// Kp < -lambda_min(N' H N). Rolling of the fingertip and the object's own motion are not in
/// this model (docs/robust_planning.md compares it with Bullet).
struct FingerStiffness {
  std::string hand;
  std::string finger;
  /// -lambda_min(N' H N) (N m/rad): the joint stiffness below which the finger buckles; <= 0
  /// when the contact force stiffens the finger, 0 when J has no null space.
  double critical_kp = 0.0;
};

/// The stiffness check of a plan (one FingerStiffness per planned contact, in problem order).
struct StiffnessCheck {
  std::vector<FingerStiffness> fingers;
  double critical_kp = 0.0;  ///< max over the fingers, and >= 0 (N m/rad)
};

/// Evaluates the check at the scene's grasp configuration (HoldHand::q0) for the forces of
/// `plan`. H is taken by central differences of the contact Jacobian (step 1e-6 rad: the
/// truncation error ~h^2 |d^4 p| and the rounding error ~eps |J| / h are both ~1e-12 of |J|).
/// The bodies are left at q0. Throws std::invalid_argument when the plan has no forces for the
/// scene's contacts.
StiffnessCheck CheckGraspStiffness(const HoldScene& scene, const gfo::GraspSolution& plan);

/// How the impedance controller's stiffness follows the plan: Kp = max(nominal_kp,
/// safety_factor * critical_kp), the same for every joint.
struct StiffnessRule {
  double nominal_kp = 1.0;     ///< N m/rad: the stiffness of a lightly loaded grasp
  double safety_factor = 2.0;  ///< the margin over the buckling stiffness
  bool IsValid(std::string* why) const;
  double Kp(const StiffnessCheck& check) const;
};

}  // namespace bigrasp::physics
