#pragma once
// A grasp scene: hands loaded from URDF and set up around one object, with every
// fingertip contact found by FCL and its Jacobian taken from the btMultiBody.
// The C++ description (SceneSpec) is what configs/*.yaml parses into.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_problem.h"
#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/contact_query.h"
#include "bigrasp/physics/grasp_setup.h"
#include "bigrasp/physics/kinematics.h"
#include "bigrasp/physics/object_model.h"
#include "bigrasp/physics/standard_gravity.h"
#include "bigrasp/physics/urdf_loader.h"

class btRigidBody;

namespace bigrasp::physics {

/// One hand: its URDF, where its root link sits, and how its fingers are set.
struct HandSpec {
  std::string name;       ///< e.g. "right", "left"; names the contacts' hand
  std::string urdf_path;  ///< absolute, or relative to the working directory
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();  ///< pose of the URDF root link in W
  std::map<std::string, std::string> package_paths;  ///< package name -> directory (package://)
  GraspSetup setup;
  // What the URDF lacks, supplied here (UrdfLoadOptions of the same meaning).
  /// Density (kg/m^3) of the collision geometry of links without <inertial>.
  std::optional<double> inertia_density_kg_m3;
  /// Total hand mass (kg), spread over the links without <inertial> by collision volume.
  std::optional<double> mass_kg;
  /// Effort limit (N m) of every movable joint whose URDF effort is 0 or absent.
  std::optional<double> effort_limit_nm;
  /// Effort limit (N m) per joint, for joints whose URDF effort is 0 or absent.
  std::map<std::string, double> effort_limits_nm;
  /// Fingertips by name, instead of the link naming convention (FindFingertips).
  std::vector<FingertipOverride> fingertips;

  bool IsValid(std::string* why) const;
};

enum class ObjectShape { kEllipsoid, kMesh };
const char* ToString(ObjectShape shape);  ///< "ellipsoid" | "mesh"

/// The grasped object. Its mass properties are the shape's at uniform density unless given (by
/// a URDF or here); its centre of mass is the GFO reference point. A mesh object is either
/// `mesh_file` (with an optional `collision_mesh_file`) or `urdf`.
struct ObjectSpec {
  ObjectShape shape = ObjectShape::kEllipsoid;
  Eigen::Vector3d semi_axes_m = Eigen::Vector3d(0.14, 0.09, 0.09);  ///< ellipsoid (m)
  std::string mesh_file;  ///< mesh: the exact surface, OBJ or STL, in metres, object frame O
  /// mesh: a one-link URDF (ParseObjectUrdf) instead of mesh_file: its visual mesh is the exact
  /// surface, its collision elements the Bullet shape, its <inertial> the mass properties; O is
  /// its link frame.
  std::string urdf;
  std::map<std::string, std::string> package_paths;  ///< urdf: package name -> directory
  /// mesh_file: a multi-piece mesh for Bullet (LoadConvexPieces), in O; FCL keeps mesh_file.
  std::string collision_mesh_file;
  /// mesh: Bullet's shape of it (ObjectModel::MeshCollision) when no pieces are given (no
  /// collision_mesh_file, no URDF <collision>); FCL always has the exact mesh.
  ObjectModel::MeshCollision mesh_collision = ObjectModel::MeshCollision::kConvexHull;
  /// mesh, kConvexDecomposition: the decomposition's limits (MakeObjectModel names
  /// max_pieces_per_component "object.decomposition.max_pieces" in its error).
  ConvexDecompositionOptions decomposition;
  /// The mass used (kg). A URDF's <inertial> inertia is scaled by mass_kg / its mass.
  double mass_kg = 0.218;
  /// mass_kg was read from the URDF's <inertial> (the scenario gives no mass); for reports.
  bool mass_from_urdf = false;
  /// mesh: the centre of mass in O (m), over the URDF's and the surface's.
  std::optional<Eigen::Vector3d> center_of_mass_m;
  /// mesh: the inertia about the centre of mass, axes of O (kg m^2), over the URDF's (unscaled)
  /// and the surface's.
  std::optional<Eigen::Matrix3d> inertia_kg_m2;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  ///< pose of the object frame O in W

  bool IsValid(std::string* why) const;
};

/// The ObjectModel of `spec` (ObjectModel::Ellipsoid, or a mesh object from mesh_file or urdf
/// with its pieces and mass properties). A mesh_file or URDF visual that is a set of
/// overlapping pieces (FindOverlappingPieces), or several pieces not closed, is refused with the
/// advice to give it as the collision mesh. Throws std::runtime_error whose message starts with
/// the field ("object.mesh_file: PATH: ...").
ObjectModel MakeObjectModel(const ObjectSpec& spec);

/// Everything needed to build a scene.
struct SceneSpec {
  std::string name;  ///< scenario name, used in messages
  ObjectSpec object;
  std::vector<HandSpec> hands;
  double mu = 0.4;  ///< fingertip-object friction
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0, 0, -kStandardGravity);  ///< (m/s^2)

  /// Checks every field; on failure names it ("hands[1].setup.targets[thumb]: not finite").
  bool IsValid(std::string* why) const;
};

/// Thrown when a scene cannot be built: a bad spec, a URDF or mesh that fails to
/// load, or a finger that cannot be put in contact. The message names the
/// scenario, hand and finger.
class GraspSceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Options of BuildGraspScene.
struct GraspSceneOptions {
  /// Fingertip contact detection (the tolerance at which a tip counts as touching).
  ContactQueryOptions contact;
  /// Friction coefficient given to every hand link collider (> 0 for friction).
  /// Bullet multiplies the two bodies' coefficients, so the object body gets
  /// SceneSpec::mu / hand_friction and every fingertip-object pair sees exactly mu.
  double hand_friction = 1.0;
  /// Build the object's Bullet body (and so its Bullet shape: a convex decomposition is
  /// computed or read from its cache here, and its errors are GraspSceneError). False leaves
  /// it to the first GraspScene::object_body(), for callers that never step Bullet.
  bool build_object_body = true;

  bool IsValid(std::string* why) const;
};

/// One fingertip contact of the scene, world frame W.
struct SceneContact {
  int hand_index = 0;               ///< index into SceneSpec::hands
  std::string hand;                 ///< HandSpec::name
  std::string finger;               ///< Fingertip::finger
  std::string link;                 ///< fingertip link (URDF name)
  int link_index = -1;              ///< its Bullet link index
  std::vector<int> dofs;            ///< the finger chain's dof indices, root first
  std::vector<std::string> joints;  ///< their URDF joint names (the Jacobian's columns)
  Eigen::Vector3d tip_center_W = Eigen::Vector3d::Zero();  ///< sphere centre (m)
  double tip_radius_m = 0.0;
  double signed_distance_m = 0.0;  ///< sphere to object (m), within the contact tolerance
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();     ///< contact point on the object (m)
  Eigen::Vector3d nhat_W = Eigen::Vector3d::UnitZ();  ///< unit normal INTO the object
  Eigen::Matrix3Xd J_WC;    ///< PointJacobian of the tip link at p_WC w.r.t. dofs (m/rad)
  Eigen::Matrix3Xd Jr_W;    ///< AngularJacobian of the tip link w.r.t. dofs (rad/s per rad/s)
  Eigen::VectorXd tau_max;  ///< URDF effort limits of dofs (N m)
};

/// Hands set up around an object, with their contacts. Owns the hands'
/// ArticulatedBody objects, the ObjectModel and the object's dynamic rigid body;
/// borrows the Bullet world only between AddToWorld and RemoveFromWorld (the
/// destructor removes everything it added).
class GraspScene {
 public:
  ~GraspScene();
  GraspScene(const GraspScene&) = delete;
  GraspScene& operator=(const GraspScene&) = delete;

  const SceneSpec& spec() const { return spec_; }
  const GraspSceneOptions& options() const { return options_; }

  int num_hands() const { return static_cast<int>(hands_.size()); }
  ArticulatedBody& hand(int i) { return *hands_.at(i); }
  const ArticulatedBody& hand(int i) const { return *hands_.at(i); }
  /// Fingertips of hand i (FindFingertips order).
  const std::vector<Fingertip>& fingertips(int i) const { return fingertips_.at(i); }
  /// The set-up outcome of hand i.
  const GraspSetupResult& setup_result(int i) const { return setup_results_.at(i); }

  const ObjectModel& object() const { return *object_; }
  const ContactQuery& contact_query() const { return *contact_query_; }
  /// Pose of the object frame O as specified (the set-up and contacts use it).
  const Eigen::Isometry3d& X_WO() const { return spec_.object.X_WO; }
  /// The object's centre of mass in W: the GFO reference point (m).
  Eigen::Vector3d p_WCom() const;
  /// The object's dynamic rigid body, at X_WO (see GraspSceneOptions::hand_friction); built on
  /// the first call unless GraspSceneOptions::build_object_body built it.
  btRigidBody& object_body();

  /// Every fingertip in contact, hands in spec order, fingers in fingertip order.
  const std::vector<SceneContact>& contacts() const { return contacts_; }

  /// Recomputes contacts() from the hands' current configuration and the object
  /// pose X_WO (e.g. taken from object_body()); only fingers in contact count.
  /// Returns the number of contacts.
  int UpdateContacts(const Eigen::Isometry3d& X_WO);

  /// Adds the hands (multibodies, colliders, limits) and the object body to
  /// `world`. Throws std::logic_error if already in a world.
  void AddToWorld(btMultiBodyDynamicsWorld& world);
  /// Removes everything AddToWorld added. Idempotent.
  void RemoveFromWorld();
  bool in_world() const { return world_ != nullptr; }

 private:
  friend std::unique_ptr<GraspScene> BuildGraspScene(const SceneSpec&, const GraspSceneOptions&);
  GraspScene(SceneSpec spec, GraspSceneOptions options);

  SceneSpec spec_;
  GraspSceneOptions options_;
  std::vector<std::unique_ptr<ArticulatedBody>> hands_;
  std::vector<std::vector<Fingertip>> fingertips_;
  std::vector<GraspSetupResult> setup_results_;
  std::unique_ptr<ObjectModel> object_;
  std::unique_ptr<ContactQuery> contact_query_;
  std::unique_ptr<btRigidBody> object_body_;
  std::vector<SceneContact> contacts_;
  btMultiBodyDynamicsWorld* world_ = nullptr;  // borrowed while added
};

/// Loads every hand (LoadUrdf at HandSpec::X_WR), runs its grasp set-up against
/// the object, and finds every fingertip contact with ContactQuery. Throws
/// GraspSceneError naming the scenario, hand and finger when the spec is
/// invalid, a file fails to load, or a finger required to touch does not (with
/// the distance left); std::invalid_argument for bad options.
std::unique_ptr<GraspScene> BuildGraspScene(const SceneSpec& spec,
                                            const GraspSceneOptions& options = {});

/// Hand `hand` of `spec` as BuildGraspScene loads it (LoadUrdf at HandSpec::X_WR, with the
/// spec's masses, effort limits, fingertips and options.hand_friction), at its URDF's zero
/// configuration: no grasp set-up. For a second copy of a built scene's hands. Throws
/// GraspSceneError naming the scenario and hand when the URDF fails to load, std::out_of_range
/// for a hand index out of range.
std::unique_ptr<ArticulatedBody> LoadSceneHand(const SceneSpec& spec, int hand,
                                               const GraspSceneOptions& options = {});

/// Options of ToGraspProblem.
struct GraspProblemOptions {
  /// When set, every contact is a soft finger with this torsional radius (m),
  /// using the fingertip link's rotational Jacobian.
  std::optional<double> soft_gamma_m;
};

/// The GFO problem of the scene (docs/formats.md): mu, the contacts with their
/// Jacobians and the URDF effort limits as tau_max, the reference point at the
/// object's CoM, w_e = [mass * gravity_W; 0] (the object's weight), provenance
/// (link, joints, tip centre and radius) and the "scene" block as JSON text
/// (hands: name, urdf, base_pose {xyz, quat_wxyz} of the URDF root link,
/// joint_positions; object: shape, semi_axes | mesh_file, pose, mass_kg).
gfo::GraspProblem ToGraspProblem(const GraspScene& scene, const GraspProblemOptions& options = {});

/// The "scene" block alone (JSON object text).
std::string SceneJson(const GraspScene& scene);

}  // namespace bigrasp::physics
