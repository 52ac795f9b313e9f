#pragma once
// The joint impedance Kp (q0 - q) - Kd qdot of a finger controller, and the implicit form in
// which Bullet's constraint solver integrates it.

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace bigrasp::physics {

/// Joint-space gains of the finger controller.
struct JointGains {
  double kp = 0.0;  ///< stiffness about q0 (N m/rad, or N/m for a prismatic joint)
  double kd = 0.0;  ///< damping (N m s/rad, or N s/m)
};

/// How the joint impedance enters a Bullet step of length h.
enum class ImpedanceLaw {
  /// Per step: explicit while h <= kAutoExplicitFraction x the explicit law's stable step on the
  /// body (LargestStableStep, evaluated when the controller starts), implicit beyond. The
  /// explicit law is the more accurate of the two where it is stable (semi-implicit Euler keeps
  /// a spring's energy; backward Euler damps the fingers' fast modes and couples the joints to
  /// the contacts within the step), so a hold at a small step is the explicit law's bit for bit.
  kAuto,
  /// Backward Euler in the constraint solver (ImplicitJointImpedance): the torque of the step is
  /// Kp (q0 - q_next) - Kd qdot_next, at the END of the step, solved together with the contacts.
  /// Stable at any step and any gain.
  kImplicit,
  /// The torque Kp (q0 - q) - Kd qdot at the START of the step, added with addJointTorque. Stable
  /// only while h < LargestStableStep(), a few milliseconds on a light fingertip link.
  kExplicit,
};
const char* ToString(ImpedanceLaw law);  ///< "auto" | "implicit" | "explicit"
bool ParseImpedanceLaw(const std::string& s, ImpedanceLaw* law);

/// kAuto takes the explicit law up to this fraction of its stable step. The step is evaluated
/// at the configuration the controller starts in, and the hand's mass matrix changes a little
/// as the fingers move: 10 % is the margin for that.
constexpr double kAutoExplicitFraction = 0.9;

/// The largest step (s) at which the explicit law keeps a joint of inertia `inertia` (kg m^2,
/// or kg) stable under semi-implicit Euler, Bullet's integrator: the step's map of (q, qdot) has
/// determinant 1 - h Kd / I and trace 2 - (h^2 Kp + h Kd) / I, inside the unit circle while
/// h^2 Kp + 2 h Kd < 4 I, i.e. h < 4 I / (Kd + sqrt(Kd^2 + 4 Kp I)) (2 / omega without damping,
/// 2 I / Kd without stiffness). +inf without gains.
double ExplicitStableStep(double inertia, const JointGains& gains);

/// The joint-space mass matrix M(q) of `body` at its current configuration (dofs x dofs, kg m^2
/// for revolute joints): sum over links of m J_v' J_v + J_w' I_W J_w at each link's centre of
/// mass, from Bullet's own constraint Jacobians (a fixed base contributes nothing).
Eigen::MatrixXd JointSpaceMassMatrix(const btMultiBody& body);

/// The largest step at which `law` with the same `gains` on every joint is stable on `body` at
/// its current configuration (s): with K = Kp I and D = Kd I, the modes of M(q) decouple, and
/// the binding one has the smallest eigenvalue of M(q) as its inertia (ExplicitStableStep).
/// +inf for the implicit and the auto law, and for a body without joints.
double LargestStableStep(const btMultiBody& body, const JointGains& gains, ImpedanceLaw law);

namespace internal {
class ImpedanceRow;
}  // namespace internal

/// The implicit joint spring-damper of one multibody: one constraint row per 1-dof joint, added
/// to the world's multibody constraint solver. In a step of length h (the solver's step, so it
/// follows substeps), the row's impulse is
///   lambda = h [Kp (q0 - q - h qdot') - Kd qdot'],
/// qdot' the joint velocity after the step and q + h qdot' the position after it (Bullet's
/// semi-implicit Euler): the soft constraint qdot' + lambda / (h (h Kp + Kd)) =
/// Kp (q0 - q) / (h Kp + Kd), entered with Bullet's constraint-force mixing. The impulse is
/// bounded to [lower, upper] h, so that the spring plus the controller's explicit torque stays
/// within the joint's effort limit. A row with Kp = Kd = 0 is left out of the solve.
///
/// Adds its constraints to `world` on construction and removes them on destruction; borrows the
/// world and the body, which must outlive it. Every link of the body with a joint must have one
/// dof (revolute or prismatic), otherwise std::invalid_argument.
class ImplicitJointImpedance {
 public:
  ImplicitJointImpedance(btMultiBodyDynamicsWorld& world, btMultiBody& body);
  ~ImplicitJointImpedance();
  ImplicitJointImpedance(const ImplicitJointImpedance&) = delete;
  ImplicitJointImpedance& operator=(const ImplicitJointImpedance&) = delete;

  /// The spring's rest positions (dof order) and the gains of every row.
  void SetTarget(const Eigen::Ref<const Eigen::VectorXd>& q0, const JointGains& gains);
  /// Bounds of the spring-damper's torque in the coming steps (N m, dof order; lower <= 0 <=
  /// upper, +-inf for none).
  void SetTorqueBounds(const Eigen::Ref<const Eigen::VectorXd>& lower,
                       const Eigen::Ref<const Eigen::VectorXd>& upper);

  /// While inactive, the rows take no part in the solve (the impulse of such a step is 0).
  void SetActive(bool active);
  /// The spring-damper torque of the last solved step (N m, dof order): impulse / h.
  Eigen::VectorXd LastTorques() const;
  /// Whether row k's impulse ended at one of its bounds in the last solved step.
  bool RowSaturated(Eigen::Index k) const;

 private:
  btMultiBodyDynamicsWorld* world_;
  std::vector<std::unique_ptr<internal::ImpedanceRow>> rows_;  // dof order
};

}  // namespace bigrasp::physics
