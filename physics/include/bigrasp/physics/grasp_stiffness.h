#pragma once
// The joint stiffness a planned grasp needs: the contact forces' geometric stiffness against the
// impedance controller's joint stiffness.

#include <Eigen/Core>
#include <limits>
#include <string>

#include "bigrasp/gfo/grasp_solver.h"

namespace bigrasp::physics {

struct HoldScene;

/// The linearised stiffness of a held grasp.
///
/// Model: the object (6 dof: CoM translation and rotation) and every finger joint, each joint a
/// spring Kp about the grasp configuration, and each loaded contact a point held fixed both on
/// its fingertip link and on the object (no sliding, no rolling). At the plan, the contact
/// constraints carry exactly the planned forces f_i, so the stiffness of the constrained
/// system is N' (Kp D + K_geo) N: N spans the motions that keep every contact (the null space of
/// the stacked constraint Jacobian [-I, [r_i]x, J_i]), D selects the joints, and K_geo is
/// the Hessian of sum_i f_i . (p_i(q) - p_i(x)), linear in the forces:
///   - finger i: H_i = f_i . d^2 p_i / dq^2 (the contact point's position Hessian);
///   - object: (f_i . r_i) I - sym(f_i r_i') for the rotation, r_i from the CoM to the contact
///     (a squeeze, f_i . r_i < 0, makes it negative: squeezed objects want to turn).
/// The grasp is stable when N' (Kp D + K_geo) N is positive definite; the smallest such Kp is
/// the largest generalised eigenvalue of (-N' K_geo N, N' D N). Rolling of the fingertips is
/// not modelled (docs/robust_planning.md compares the prediction with Bullet).
struct StiffnessCheck {
  /// The joint stiffness below which the grasp buckles (N m/rad); 0 when the contact forces
  /// stiffen every motion.
  double critical_kp = 0.0;
  int loaded_contacts = 0;  ///< the contacts taken as constraints (|f| above 1e-6 of the largest)
  int free_motions = 0;     ///< the dimension of N
  /// |sum_i f_i| (N): the load the plan carries (the weight, for a gravity plan).
  double planned_load_N = 0.0;

  /// The object's CoM translation (m) under an unplanned force `force_W` (N) on its CoM, on top
  /// of the plan, at joint stiffness `kp`: |(M y)_p| with (kp B + A) y = M' [force_W; 0], in the
  /// coordinates y of the motions that keep every contact and move a joint (M, their object
  /// part; B = N' D N and A = N' K_geo N there). +inf when kp does not exceed critical_kp (the
  /// grasp buckles) and 0 without a loaded contact.
  double Deflection(double kp, const Eigen::Vector3d& force_W) const;

  /// The reduced model behind Deflection (k = the motions that move a joint).
  Eigen::MatrixXd object_motion;  ///< M: 6 x k, [dp; dtheta] of each motion
  Eigen::MatrixXd joint_metric;   ///< B: k x k
  Eigen::MatrixXd geometric;      ///< A: k x k
};

/// Evaluates the check at the scene's grasp configuration (HoldHand::q0) and object pose for the
/// forces of `plan`. The finger Hessians are central differences of the contact Jacobian (step
/// 1e-6 rad: truncation ~h^2 |d^4 p| and rounding ~eps |J| / h, both ~1e-12 of |J|). The bodies
/// are left at q0. Throws std::invalid_argument when the plan has no forces for the scene's
/// contacts.
StiffnessCheck CheckGraspStiffness(const HoldScene& scene, const gfo::GraspSolution& plan);

/// How the impedance controller's stiffness follows the plan, the same for every joint:
/// Kp = max(nominal_kp, safety_factor * critical_kp), and, when max_unplanned_deflection_m is
/// finite, at least the smallest Kp under which an unplanned force of
/// unplanned_load_fraction * planned_load_N along any world axis moves the object by at most
/// max_unplanned_deflection_m. The plan's forces carry the planned load; a load the
/// plan did not foresee (a push, a heavier object) is carried by the grasp's stiffness, and the
/// deflection it causes is what rolls a fingertip off an edge.
struct StiffnessRule {
  double nominal_kp = 1.0;     ///< N m/rad: the stiffness of a lightly loaded grasp
  double safety_factor = 2.0;  ///< the margin over the buckling stiffness
  /// The unplanned force, as a fraction of the planned load: 0.05, the robustness suite's push.
  double unplanned_load_fraction = 0.05;
  /// The largest deflection under it (m); +inf (the default) leaves the deflection out of the
  /// rule. A finite bound stiffens the joints against pushes, and stiffer joints turn a
  /// misplaced object into contact force: docs/robust_planning.md measures both sides.
  double max_unplanned_deflection_m = std::numeric_limits<double>::infinity();
  bool IsValid(std::string* why) const;
  double Kp(const StiffnessCheck& check) const;
};

}  // namespace bigrasp::physics
