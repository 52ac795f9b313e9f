#pragma once
// What Bullet's contact manifolds say about a grasped object after one step: per tracked
// fingertip link, whether it touches, the force it applied and how much of its friction cone it
// used. One measurement for everyone who judges a grasp in Bullet (the validator's hold, the
// embedding controller's running metrics).

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <Eigen/Core>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace bigrasp::physics {

/// Options of a ContactMeasurement.
struct ContactMeasurementOptions {
  /// A tracked link is present in a step when its manifold with the object has a point at
  /// distance <= this (m). 1 mm: twice bigrasp's 0.5 mm object margin, so a contact resting on
  /// the margin is never counted as gone.
  double contact_distance_tolerance_m = 1e-3;

  bool IsValid(std::string* why) const;
};

/// One tracked link in one step.
struct MeasuredContact {
  bool present = false;  ///< a manifold point within the distance tolerance
  int num_points = 0;    ///< manifold points between the link and the object
  /// Force the link applied TO THE OBJECT (N, world): the sum over the manifold's points of
  /// (m_appliedImpulse n_B + m_appliedImpulseLateral1 d1 + m_appliedImpulseLateral2 d2) / dt,
  /// negated when the object is the manifold's body B.
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();
  /// max over the points with a positive normal impulse of |lateral impulse| / (mu normal
  /// impulse); 0 when no point carries normal force; +inf for mu = 0 with lateral impulse.
  double utilization = 0.0;
  /// Sum of the points' normal impulses (N s).
  double normal_impulse_Ns = 0.0;
  /// Normal-impulse-weighted mean of the contact points in the object's collision-object frame
  /// (m); valid when normal_impulse_Ns > 0. Tracks sliding and rolling on the object.
  Eigen::Vector3d p_B_mean = Eigen::Vector3d::Zero();
  /// Bullet's combined friction coefficient of the last point seen (m_combinedFriction), or -1.
  double combined_friction = -1.0;
};

/// All tracked links in one step.
struct StepContacts {
  std::vector<MeasuredContact> contacts;  ///< in the order the links were given
  /// A collider that is not tracked (a palm, a finger's middle link, another body) pushed on the
  /// object: some point of its manifold carries a positive normal impulse.
  bool untracked_contact = false;
};

/// Reads a step's manifolds for one object and a set of tracked multibody links. Borrows the
/// object's collision object (a btRigidBody or a multibody's base collider); the multibodies are
/// only compared by address. Call after the step (e.g. in a post-tick callback, or after
/// stepSimulation with one internal step), when m_appliedImpulse* hold that step's impulses.
class ContactMeasurement {
 public:
  /// `links`: (multibody, Bullet link index, -1 for the base) of each tracked link.
  /// Throws std::invalid_argument for invalid options or a duplicate link.
  ContactMeasurement(const btCollisionObject& object,
                     const std::vector<std::pair<const btMultiBody*, int>>& links,
                     const ContactMeasurementOptions& options = ContactMeasurementOptions());

  /// The step's measurement. `mu` (>= 0) scales the utilisation; `dt` (> 0, s) the step that
  /// produced the impulses. Only reads the manifolds (Bullet's accessor is not const). Throws
  /// std::invalid_argument for a bad mu or dt.
  StepContacts Measure(btDispatcher& dispatcher, double mu, double dt) const;

  int num_links() const { return static_cast<int>(links_.size()); }
  const ContactMeasurementOptions& options() const { return options_; }

 private:
  const btCollisionObject* object_;
  std::vector<std::pair<const btMultiBody*, int>> links_;
  std::map<std::pair<const btMultiBody*, int>, int> index_of_link_;
  ContactMeasurementOptions options_;
};

}  // namespace bigrasp::physics
