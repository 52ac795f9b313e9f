#pragma once
// Embedding bigrasp in a Bullet world the user owns: attach hands and the
// grasped object to the user's btMultiBodyDynamicsWorld, and build / solve the grasp force
// problem from the world's current state. The controller that applies the torques every step
// is GraspController (grasp_controller.h).

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_problem.h"
#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/contact_query.h"
#include "bigrasp/physics/grasp_setup.h"
#include "bigrasp/physics/object_model.h"
#include "bigrasp/physics/urdf_loader.h"
#include "bigrasp/plugin/hand_description.h"

class btRigidBody;

namespace bigrasp::plugin {

class AttachedHand;  // plugin/embed/src/attached_hand.h

/// Options of a GraspAttachment.
struct AttachmentOptions {
  /// When a fingertip sphere counts as touching the object (FCL signed distance <= tolerance).
  physics::ContactQueryOptions contact;
  /// Friction coefficient the optimiser plans with. Unset: Bullet's own combined coefficient,
  /// the product of the fingertip collider's and the object's friction (Bullet's default rule;
  /// a user contact-added callback that changes it is not seen), which must then be the same for
  /// every fingertip (checked when a problem is built).
  std::optional<double> mu;
  /// When set, every contact is a soft finger with this torsional radius (m).
  std::optional<double> soft_gamma_m;

  bool IsValid(std::string* why) const;
};

/// How AddUrdfHand loads and poses a hand.
struct UrdfHandOptions {
  /// Pose of the URDF root link (load.X_WR), link friction, damping, ... (urdf_loader.h).
  physics::UrdfLoadOptions load;
  /// Joint angles to set after loading (URDF joint name -> rad); others stay at 0.
  std::map<std::string, double> joint_positions;
  /// When set, the hand's fingers are put on the object by physics::RunGraspSetup (explicit
  /// angles, auto-close or contact targets) against the attached object at its current pose;
  /// the object must be attached first. Every finger it asks for must end in contact.
  std::optional<physics::GraspSetup> setup;
};

enum class AttachStatus {
  kOk,
  kInvalidInput,  ///< a bad description, option or argument (the message names it)
  kLoadFailed,    ///< the URDF could not be loaded
  kSetupFailed,   ///< the grasp set-up left a finger out of contact
};
const char* ToString(AttachStatus status);  ///< "ok" | "invalid_input" | "load_failed" | ...

/// Outcome of an Add/Set call. Nothing is added to the world unless status is kOk.
struct AttachResult {
  AttachStatus status = AttachStatus::kOk;
  std::string message;  ///< empty on kOk
  int hand_index = -1;  ///< the new hand's index (AddUrdfHand / AddHand)
  /// AddUrdfHand with a setup: the per-finger outcome.
  std::optional<physics::GraspSetupResult> setup;
  bool ok() const { return status == AttachStatus::kOk; }
};

/// Status of a problem built from the world, or of a solve.
enum class ProblemStatus {
  kOk,
  kNotReady,     ///< no hand or no object attached
  kNoContacts,   ///< no fingertip touches the object
  kBadFriction,  ///< mu unset and the fingertips' Bullet friction products differ
  kInvalid,      ///< the assembled problem is invalid (e.g. a joint without torque limit)
};
const char* ToString(ProblemStatus status);  ///< "ok" | "not_ready" | "no_contacts" | ...

/// Where contact i of a problem built from the world comes from.
struct ContactSource {
  int hand = 0;                    ///< hand index in the attachment
  int fingertip = 0;               ///< index into that hand's HandDescription::fingertips
  int link = -1;                   ///< Bullet link index of the fingertip link
  std::vector<int> dofs;           ///< dof of each Jacobian column
  double signed_distance_m = 0.0;  ///< FCL sphere-object distance (m), <= the contact tolerance
};

/// The grasp force problem at the world's current state.
struct WorldProblem {
  ProblemStatus status = ProblemStatus::kNotReady;
  std::string message;
  /// Contacts: every touching fingertip, hands in attachment order, fingertips in description
  /// order; p_WC, nhat_W from FCL at the current link transforms; J_WC at the current
  /// configuration; tau_max from the description. Reference point: the object's centre of mass;
  /// w_e = Load().
  gfo::GraspProblem problem;
  std::vector<ContactSource> sources;                      ///< one per problem contact
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  ///< object pose used
  bool ok() const { return status == ProblemStatus::kOk; }
};

/// A solve at the world's current state.
struct WorldSolve {
  WorldProblem problem;
  /// Set when problem.ok(): the optimiser's answer (its own status: optimal, infeasible, ...).
  std::optional<gfo::GraspSolution> solution;
  /// problem.ok() and the solution is optimal.
  bool ok() const { return solution && solution->status == gfo::SolveStatus::kOptimal; }
};

/// Attaches hands and one grasped object to a Bullet multibody world that the USER owns.
///
/// Ownership: the attachment borrows the world, every user body (btMultiBody hands, the object
/// body) and the ObjectModel; they must outlive it (or Detach() must be called first). It owns
/// only what it creates: the hands loaded by AddUrdfHand (added to the world by it, removed by
/// Detach). It never changes user bodies, their friction, flags or the world's settings.
///
/// Not thread-safe; use it from the thread that steps the world.
class GraspAttachment {
 public:
  /// Throws std::invalid_argument if !options.IsValid().
  explicit GraspAttachment(btMultiBodyDynamicsWorld& world,
                           const AttachmentOptions& options = AttachmentOptions());
  ~GraspAttachment();  ///< Detach()
  GraspAttachment(const GraspAttachment&) = delete;
  GraspAttachment& operator=(const GraspAttachment&) = delete;

  /// Loads a hand from URDF (physics::LoadUrdf), sets its joints, optionally runs the grasp
  /// set-up against the object, and adds it to the world. Fingertips: physics::FindFingertips;
  /// tau_max: the URDF effort limits. `name` must be unique.
  AttachResult AddUrdfHand(const std::string& name, const std::string& urdf_path,
                           const UrdfHandOptions& options = UrdfHandOptions());

  /// Attaches a hand the user built and added to the world. Borrowed; not added or removed.
  AttachResult AddHand(btMultiBody& body, const HandDescription& description);

  /// The grasped object: a dynamic btRigidBody already in the world, whose centre-of-mass frame
  /// is the ObjectModel's body frame B (as ObjectModel::MakeRigidBody makes it). The model
  /// gives the collision geometry for FCL; the mass is read from Bullet (1 / inverse mass) each
  /// time the load is needed, so the load follows a mass the user changes. Replaces any
  /// previous object. Both are borrowed.
  AttachResult SetObject(btRigidBody& body, const physics::ObjectModel& model);
  /// The same for an object that is the (floating) base of a btMultiBody: its base frame is B,
  /// its mass getBaseMass(); the multibody's links, if any, are not part of the object.
  AttachResult SetObject(btMultiBody& body, const physics::ObjectModel& model);

  /// A wrench the user applies to the object beyond its weight (N; N m about its centre of
  /// mass; world frame). bigrasp plans for it but does not apply it.
  void SetExternalWrench(const gfo::Vector6d& w_W);
  const gfo::Vector6d& external_wrench() const { return external_wrench_W_; }

  /// The load the grasp must balance now: [m g + f_ext; m_ext], with m and g the object's Bullet
  /// mass and gravity (btRigidBody::getGravity, or the world's for a multibody base).
  gfo::Vector6d Load() const;

  /// The grasp force problem at the current world state (see WorldProblem).
  WorldProblem CurrentProblem() const;
  /// CurrentProblem() solved with gfo::Solve (method, cost, tolerances from `options`).
  /// Throws std::invalid_argument only for invalid `options`.
  WorldSolve Solve(const gfo::SolveOptions& options = gfo::SolveOptions()) const;

  /// Removes from the world everything the attachment added (the URDF hands) and forgets every
  /// borrowed body. Idempotent. A GraspController on this attachment must be disabled first
  /// (its destructor or Disable() does it); Detach() throws std::logic_error otherwise.
  void Detach();

  btMultiBodyDynamicsWorld& world() const { return *world_; }
  const AttachmentOptions& options() const { return options_; }
  int num_hands() const { return static_cast<int>(hands_.size()); }
  const std::string& hand_name(int i) const;
  btMultiBody& hand_body(int i) const;
  const HandDescription& hand_description(int i) const;
  /// The ArticulatedBody of a hand loaded by AddUrdfHand, or nullptr for a user-built hand.
  physics::ArticulatedBody* urdf_hand(int i) const;
  bool has_object() const { return object_model_ != nullptr; }
  /// Current pose of the object frame O (from the Bullet body frame: X_WB * X_OB^-1).
  /// Throws std::logic_error without an object.
  Eigen::Isometry3d X_WO() const;
  /// The object's Bullet collision object (rigid body, or the multibody's base collider; may be
  /// null for a multibody without a base collider). Throws std::logic_error without an object.
  const btCollisionObject* object_collision_object() const;
  /// Object mass from Bullet (kg). Throws std::logic_error without an object.
  double object_mass_kg() const;
  const physics::ObjectModel& object_model() const;
  const physics::ContactQuery& contact_query() const;

  /// Internal: the hand abstraction the controller drives.
  AttachedHand& hand(int i) const;
  /// Internal: set by GraspController while it is enabled, so that Detach() can refuse.
  void set_controller_active(bool active) { controller_active_ = active; }

 private:
  AttachResult AddAttachedHand(std::unique_ptr<AttachedHand> hand);

  btMultiBodyDynamicsWorld* world_;
  AttachmentOptions options_;
  std::vector<std::unique_ptr<AttachedHand>> hands_;
  btRigidBody* object_rigid_ = nullptr;      // borrowed
  btMultiBody* object_multibody_ = nullptr;  // borrowed
  const physics::ObjectModel* object_model_ = nullptr;
  std::unique_ptr<physics::ContactQuery> contact_query_;
  gfo::Vector6d external_wrench_W_ = gfo::Vector6d::Zero();
  bool controller_active_ = false;
};

}  // namespace bigrasp::plugin
