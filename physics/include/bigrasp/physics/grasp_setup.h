#pragma once
// The three ways to say where a hand's fingers are: explicit
// joint angles, auto-close along a joint-space direction until FCL reports
// contact, and contact targets reached by damped least-squares IK.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "bigrasp/physics/mesh_creases.h"

namespace bigrasp::physics {

class ArticulatedBody;
class ContactQuery;
struct ContactQueryOptions;
struct Fingertip;

/// How a hand's grasp configuration is specified.
enum class GraspSetupMode {
  kJointPositions,  ///< joint angles given explicitly; contacts are only checked
  kAutoClose,       ///< each finger closes from a pre-grasp until its tip touches
  kContactTargets,  ///< each fingertip is put on a target point by IK
};
/// "joint_positions" | "auto_close" | "contact_targets"
const char* ToString(GraspSetupMode mode);
bool ParseGraspSetupMode(const std::string& s, GraspSetupMode* mode);

/// Auto-close: q(s) = clamp(q_pre + s * d / |d|, limits), s >= 0 increasing in
/// coarse steps until the fingertip sphere's signed distance to the object
/// becomes <= 0; the last step is then bisected.
struct AutoCloseOptions {
  double step_rad = 0.01;  ///< coarse step of s (rad of joint-space travel); a 12 mm tip
                           ///< 120 mm from the base moves ~1.2 mm per step, less than its radius
  double max_travel_rad = 4.0;  ///< give up (status kNoContact) after this much travel (rad)
  double tolerance_m = 1e-4;    ///< bisection stops when the final signed distance is in
                                ///< [-tolerance_m, 0] (m): 0.1 mm
  /// IsValid bounds the coarse steps, max_travel_rad / step_rad, so that a tiny step cannot
  /// turn set-up into a run of millions of distance queries (each ~10 us to 1 ms with a mesh).
  /// The default is 400 steps; 1e5 still finishes within seconds on a primitive object.
  static constexpr double kMaxCoarseSteps = 1e5;
  /// The bisection halves the last coarse step at most this often: 60 halvings take any step
  /// below the spacing of doubles near s, so more would never change the answer.
  static constexpr int kMaxBisections = 200;

  bool IsValid(std::string* why) const;
};

/// Contact targets: damped least-squares IK on the fingertip sphere centre,
/// dq = J^T (J J^T + lambda^2 I)^-1 e, clamped to the joint limits each step.
struct InverseKinematicsOptions {
  double damping_m = 5e-3;       ///< lambda (m): regularises near singular configurations
  int max_iterations = 500;      ///< per finger and per seed
  double tolerance_m = 1e-6;     ///< stop when |c(q) - c_target| <= tolerance_m (m)
  double max_step_rad = 0.1;     ///< largest joint change per iteration (rad), keeps steps local
  double max_residual_m = 2e-4;  ///< a finger whose best residual exceeds this is kUnreachable (m)
  /// Deterministic restarts: the start pose, then Halton points over the finger's
  /// joint ranges, until one reaches tolerance with the finger's other links clear.
  int num_seeds = 16;
  /// Upper bounds IsValid enforces: a finger costs at most kMaxIterations * kMaxSeeds
  /// damped least-squares steps (2.56e6, a few seconds), whatever the scenario asks for.
  /// The defaults (500 x 16) converge on every bundled scenario within a few hundred steps.
  static constexpr int kMaxIterations = 10000;
  static constexpr int kMaxSeeds = 256;

  bool IsValid(std::string* why) const;
};

/// A contact target on the object surface.
struct ContactTarget {
  enum class Kind {
    kPoint,   ///< p_O, projected onto the surface (closest point)
    kAngles,  ///< ContactQuery::SurfacePoint(azimuth, elevation): the parametric point on
              ///< an ellipsoid, the ray from the CoM on a mesh
  };
  Kind kind = Kind::kPoint;
  Eigen::Vector3d p_O = Eigen::Vector3d::Zero();  ///< kPoint: object frame O (m)
  double azimuth_rad = 0.0;                       ///< kAngles
  double elevation_rad = 0.0;                     ///< kAngles

  static ContactTarget Point(const Eigen::Vector3d& p_O);
  static ContactTarget Angles(double azimuth_rad, double elevation_rad);
};

/// Where the fingers of one hand go. Finger names are those of the hand's
/// fingertips (FindFingertips), e.g. "index", "middle", "ring", "thumb".
struct GraspSetup {
  GraspSetupMode mode = GraspSetupMode::kJointPositions;
  /// URDF joint name -> angle (rad). kJointPositions: the configuration itself;
  /// kAutoClose: the pre-grasp; kContactTargets: the IK start pose. Joints not
  /// named start at 0 clamped into their limits.
  std::map<std::string, double> joint_positions;
  /// kAutoClose: finger -> (joint name -> direction component). A finger not
  /// named closes along +1 on every joint of its chain except the first (the
  /// abduction joint on fingers; see assets/hands/README.md for the convention).
  std::map<std::string, std::map<std::string, double>> close_directions;
  /// kContactTargets: finger -> target on the object. The target is projected
  /// onto the surface; the sphere centre goes to p_target + radius * outward normal.
  std::map<std::string, ContactTarget> targets;
  /// Fingers that must end in contact; empty means every fingertip of the hand.
  /// Other fingers stay at their start pose (status kFree) and give no contact.
  std::vector<std::string> fingers;
  /// kContactTargets: the contact point of a target keeps this clear of a mesh's convex
  /// creases (MeshCreases::Place); a target whose surface point lies closer moves onto the
  /// nearest point of its face that does. clearance_m = 0 places every target as it projects.
  CreaseClearance creases;
  /// kJointPositions: a tip deeper in the object than this is kPenetrating (m).
  double max_penetration_m = 0.5e-3;
  AutoCloseOptions auto_close;
  InverseKinematicsOptions ik;

  bool IsValid(std::string* why) const;
};

enum class FingerSetupStatus {
  kInContact,      ///< the fingertip touches the object (within the contact tolerance)
  kNoContact,      ///< auto-close ran to its joint limits / travel without touching, or the
                   ///< given joint angles leave the tip off the object
  kPenetrating,    ///< the given joint angles push the tip into the object beyond tolerance
  kUnreachable,    ///< IK could not bring the tip to its target within max_residual_m
  kFree,           ///< not asked to touch (not in GraspSetup::fingers)
  kLinkCollision,  ///< the tip is placed but another link of the finger touches the object
};
const char* ToString(FingerSetupStatus status);

/// Outcome for one finger.
struct FingerSetupResult {
  std::string finger;
  FingerSetupStatus status = FingerSetupStatus::kNoContact;
  double signed_distance_m = 0.0;  ///< fingertip sphere to object at the final configuration (m)
  double residual_m = 0.0;         ///< IK: |c(q) - c_target| at the end (m); 0 otherwise
  /// Smallest signed distance between the object and the finger's links other
  /// than the fingertip sphere (m); > 0 means only the tip touches. Sampled
  /// (see LinkClearance), so good to ~0.3 mm.
  double link_clearance_m = 0.0;
  std::string closest_link;  ///< the link at link_clearance_m
  int iterations = 0;        ///< IK iterations or auto-close steps + bisections
  /// kContactTargets: how far the crease rule moved the contact point from the target's surface
  /// point (m); 0 when it stayed.
  double crease_shift_m = 0.0;
  std::string message;  ///< human-readable detail
};

/// Outcome for one hand.
struct GraspSetupResult {
  std::vector<FingerSetupResult> fingers;
  std::map<std::string, double> joint_positions;  ///< final configuration, every joint (rad)
  bool AllInContact() const;
  std::string Summary() const;  ///< "index: in_contact (d=+0.00 mm); thumb: unreachable ..."
};

/// Runs `setup` on one hand against the object at X_WO and leaves the hand at the
/// resulting configuration. Only the fingers' own joints move. Deterministic.
/// Throws std::invalid_argument for a bad setup, naming the field (an unknown
/// joint or finger, a finger without a target); a finger that does not end in
/// contact is a status in the result, never an exception.
GraspSetupResult RunGraspSetup(ArticulatedBody& hand, const ContactQuery& object,
                               const Eigen::Isometry3d& X_WO, const GraspSetup& setup,
                               const ContactQueryOptions& contact_options);

/// Auto-closes one finger from the hand's current configuration along the joint
/// direction `direction_dofs` (num_dofs entries, dof order; only the finger's
/// own dofs may be non-zero), then bisects to options.tolerance_m.
FingerSetupResult AutoCloseFinger(ArticulatedBody& hand, const Fingertip& tip,
                                  const ContactQuery& object, const Eigen::Isometry3d& X_WO,
                                  const Eigen::Ref<const Eigen::VectorXd>& direction_dofs,
                                  const AutoCloseOptions& options,
                                  const ContactQueryOptions& contact_options);

/// Puts one fingertip sphere on the target (projected onto the surface, then moved off the
/// mesh's convex creases by `creases`) by damped least-squares IK within the joint limits,
/// starting from the hand's current configuration; then checks the contact with FCL.
FingerSetupResult ReachContactTarget(ArticulatedBody& hand, const Fingertip& tip,
                                     const ContactQuery& object, const Eigen::Isometry3d& X_WO,
                                     const ContactTarget& target,
                                     const InverseKinematicsOptions& options,
                                     const ContactQueryOptions& contact_options,
                                     const CreaseClearance& creases = {});

/// Smallest signed distance (m) between the object at X_WO and the collision
/// geometry of Bullet link `link` of `hand`, excluding sphere colliders when
/// `skip_spheres` (the fingertip). Spheres are exact; boxes, cylinders and
/// capsules are sampled on their surface (rings <= r/2 apart with 16 points,
/// faces on a <= 2.5 mm grid), which misses a penetration only if it is
/// shallower than the sampling sag (<= 0.2 mm for the 9.8 mm phalanges);
/// convex meshes by their vertices. With `covering` (a fingertip on `link`), sample points
/// inside its tip sphere are skipped: the sphere's own distance bounds theirs from below, and
/// the pad of a mesh fingertip lies on that sphere. +inf for a link without geometry.
double LinkClearance(const ArticulatedBody& hand, int link, const ContactQuery& object,
                     const Eigen::Isometry3d& X_WO, bool skip_spheres,
                     const Fingertip* covering = nullptr);

/// Lower and upper position limits of every dof (rad or m); +-inf where the
/// joint has none.
void JointLimits(const ArticulatedBody& hand, Eigen::VectorXd* lower, Eigen::VectorXd* upper);

}  // namespace bigrasp::physics
