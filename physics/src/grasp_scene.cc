#include "bigrasp/physics/grasp_scene.h"

#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/physics/object_urdf.h"
#include "bigrasp/physics/urdf_loader.h"

namespace bigrasp::physics {
namespace {

using bigrasp::internal::Fail;

bool IsRigidTransform(const Eigen::Isometry3d& X) {
  if (!X.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = X.linear();
  // 1e-9: a rotation built from a normalised quaternion or Euler angles is
  // orthonormal to ~1e-15; anything worse is not a rotation.
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
         R.determinant() > 0;
}

std::string Prefix(const SceneSpec& spec) {
  return "scenario '" + (spec.name.empty() ? std::string("(unnamed)") : spec.name) + "': ";
}

// JSON text helpers: the physics module has no JSON library, and the scene block
// is a small fixed structure.
std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string JsonNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);  // round-trips every double
  return buf;
}

template <typename Vector>
std::string JsonArray(const Vector& v) {
  std::string out = "[";
  for (int i = 0; i < v.size(); ++i) out += (i ? ", " : "") + JsonNumber(v[i]);
  return out + "]";
}

std::string JsonPose(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  const Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
  return "{\"xyz\": " + JsonArray(Eigen::Vector3d(X.translation())) +
         ", \"quat_wxyz\": " + JsonArray(wxyz) + "}";
}

}  // namespace

const char* ToString(ObjectShape shape) {
  return shape == ObjectShape::kEllipsoid ? "ellipsoid" : "mesh";
}

bool HandSpec::IsValid(std::string* why) const {
  if (name.empty()) return Fail(why, "name: empty");
  if (urdf_path.empty()) return Fail(why, "urdf: empty path");
  if (!IsRigidTransform(X_WR)) return Fail(why, "base_pose: not a finite rigid transform");
  for (const auto& [package, dir] : package_paths) {
    if (package.empty() || dir.empty()) return Fail(why, "package_paths: empty name or directory");
  }
  UrdfLoadOptions load;
  load.derive_inertia_density_kg_m3 = inertia_density_kg_m3;
  load.derive_total_mass_kg = mass_kg;
  load.default_effort_limit = effort_limit_nm;
  load.effort_limits = effort_limits_nm;
  load.fingertips = fingertips;
  std::string detail;
  if (!load.IsValid(&detail)) return Fail(why, detail);
  if (!setup.IsValid(&detail)) return Fail(why, "grasp." + detail);
  return true;
}

bool ObjectSpec::IsValid(std::string* why) const {
  if (shape == ObjectShape::kEllipsoid) {
    if (!(semi_axes_m.allFinite() && semi_axes_m.minCoeff() > 0)) {
      return Fail(why, "semi_axes: must be finite and > 0 (m)");
    }
  } else if (mesh_file.empty() == urdf.empty()) {
    return Fail(why, urdf.empty() ? "mesh_file: empty path" : "urdf: give urdf or mesh_file");
  }
  if (!urdf.empty() && !collision_mesh_file.empty()) {
    return Fail(why, "collision_mesh_file: the URDF's <collision> gives the Bullet shape");
  }
  if (shape == ObjectShape::kEllipsoid &&
      (center_of_mass_m || inertia_kg_m2 || !collision_mesh_file.empty() || !urdf.empty())) {
    return Fail(why, "urdf, center_of_mass, inertia, collision_mesh_file: only for shape mesh");
  }
  if (center_of_mass_m && !center_of_mass_m->allFinite()) {
    return Fail(why, "center_of_mass: not finite");
  }
  if (inertia_kg_m2) {
    const std::string problem = CheckInertia(*inertia_kg_m2);
    if (!problem.empty()) return Fail(why, "inertia: " + problem);
  }
  if (!(std::isfinite(mass_kg) && mass_kg > 0)) return Fail(why, "mass_kg: must be finite and > 0");
  if (!IsRigidTransform(X_WO)) return Fail(why, "pose: not a finite rigid transform");
  return true;
}

bool SceneSpec::IsValid(std::string* why) const {
  std::string detail;
  if (!object.IsValid(&detail)) return Fail(why, "object." + detail);
  if (hands.empty()) return Fail(why, "hands: none");
  std::set<std::string> names;
  for (size_t i = 0; i < hands.size(); ++i) {
    const std::string at = "hands[" + std::to_string(i) + "]";
    if (!hands[i].IsValid(&detail)) return Fail(why, at + "." + detail);
    if (!names.insert(hands[i].name).second) {
      return Fail(why, at + ".name: duplicate hand name '" + hands[i].name + "'");
    }
  }
  if (!(std::isfinite(mu) && mu >= 0)) return Fail(why, "mu: must be finite and >= 0");
  if (!gravity_W.allFinite()) return Fail(why, "gravity: not finite");
  return true;
}

bool GraspSceneOptions::IsValid(std::string* why) const {
  std::string detail;
  if (!contact.IsValid(&detail)) return Fail(why, "contact." + detail);
  if (!(std::isfinite(hand_friction) && hand_friction >= 0)) {
    return Fail(why, "hand_friction: must be finite and >= 0");
  }
  return true;
}

GraspScene::GraspScene(SceneSpec spec, GraspSceneOptions options)
    : spec_(std::move(spec)), options_(std::move(options)) {}

GraspScene::~GraspScene() { RemoveFromWorld(); }

Eigen::Vector3d GraspScene::p_WCom() const { return spec_.object.X_WO * object_->p_OCom(); }

int GraspScene::UpdateContacts(const Eigen::Isometry3d& X_WO) {
  contacts_.clear();
  for (int h = 0; h < num_hands(); ++h) {
    const ArticulatedBody& body = *hands_[h];
    const Eigen::VectorXd effort = body.EffortLimits();
    for (const Fingertip& tip : fingertips_[h]) {
      bool free = false;
      for (const FingerSetupResult& f : setup_results_[h].fingers) {
        free = free || (f.finger == tip.finger && f.status == FingerSetupStatus::kFree);
      }
      if (free) continue;
      const Eigen::Vector3d c_W = TipCenter_W(body, tip);
      const SphereContact c = contact_query_->Query(X_WO, c_W, tip.radius_m, options_.contact);
      if (!c.in_contact) continue;
      SceneContact sc;
      sc.hand_index = h;
      sc.hand = spec_.hands[h].name;
      sc.finger = tip.finger;
      sc.link = tip.link;
      sc.link_index = tip.link_index;
      sc.dofs = tip.dofs;
      sc.joints = tip.joints;
      sc.tip_center_W = c_W;
      sc.tip_radius_m = tip.radius_m;
      sc.signed_distance_m = c.signed_distance_m;
      sc.p_WC = c.p_WC;
      sc.nhat_W = c.nhat_W;
      sc.J_WC = PointJacobian(body, tip.link_index, c.p_WC, tip.dofs);
      sc.Jr_W = AngularJacobian(body, tip.link_index, tip.dofs);
      sc.tau_max.resize(static_cast<int>(tip.dofs.size()));
      for (size_t j = 0; j < tip.dofs.size(); ++j) sc.tau_max[j] = effort[tip.dofs[j]];
      contacts_.push_back(std::move(sc));
    }
  }
  return static_cast<int>(contacts_.size());
}

btRigidBody& GraspScene::object_body() {
  if (object_body_ == nullptr) {
    // Bullet multiplies the two bodies' friction coefficients: the hands carry
    // options.hand_friction (1 by default), so the tip-object pair sees mu.
    object_body_ = object_->MakeRigidBody(spec_.object.X_WO, options_.hand_friction > 0
                                                                 ? spec_.mu / options_.hand_friction
                                                                 : spec_.mu);
  }
  return *object_body_;
}

void GraspScene::AddToWorld(btMultiBodyDynamicsWorld& world) {
  if (world_ != nullptr) throw std::logic_error("GraspScene::AddToWorld: already in a world");
  for (auto& hand : hands_) hand->AddToWorld(world);
  world.addRigidBody(&object_body());
  world_ = &world;
}

void GraspScene::RemoveFromWorld() {
  if (world_ == nullptr) return;
  world_->removeRigidBody(object_body_.get());
  for (auto& hand : hands_) hand->RemoveFromWorld();
  world_ = nullptr;
}

std::unique_ptr<ArticulatedBody> LoadSceneHand(const SceneSpec& spec, int hand_index,
                                               const GraspSceneOptions& options) {
  const HandSpec& hand = spec.hands.at(static_cast<size_t>(hand_index));
  UrdfLoadOptions load;
  load.X_WR = hand.X_WR;
  load.package_paths = hand.package_paths;
  load.friction = options.hand_friction;
  load.derive_inertia_density_kg_m3 = hand.inertia_density_kg_m3;
  load.derive_total_mass_kg = hand.mass_kg;
  load.default_effort_limit = hand.effort_limit_nm;
  load.effort_limits = hand.effort_limits_nm;
  load.fingertips = hand.fingertips;
  try {
    return LoadUrdf(hand.urdf_path, load);
  } catch (const std::exception& e) {
    throw GraspSceneError(Prefix(spec) + "hand '" + hand.name + "': " + e.what());
  }
}

std::unique_ptr<GraspScene> BuildGraspScene(const SceneSpec& spec,
                                            const GraspSceneOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("GraspSceneOptions." + why);
  if (!spec.IsValid(&why)) throw GraspSceneError(Prefix(spec) + why);
  std::unique_ptr<GraspScene> scene(new GraspScene(spec, options));

  try {
    scene->object_ = std::make_unique<ObjectModel>(MakeObjectModel(spec.object));
  } catch (const std::exception& e) {
    throw GraspSceneError(Prefix(spec) + e.what());
  }
  scene->contact_query_ = std::make_unique<ContactQuery>(*scene->object_);
  if (options.build_object_body) {
    try {
      scene->object_body();
    } catch (const MeshError& e) {
      throw GraspSceneError(Prefix(spec) + "object: " + e.what());
    }
  }

  for (size_t h = 0; h < spec.hands.size(); ++h) {
    const HandSpec& hand = spec.hands[h];
    const std::string at = Prefix(spec) + "hand '" + hand.name + "': ";
    scene->hands_.push_back(LoadSceneHand(spec, static_cast<int>(h), options));
    ArticulatedBody& body = *scene->hands_.back();
    scene->fingertips_.push_back(FindFingertips(body));
    if (scene->fingertips_.back().empty()) {
      throw GraspSceneError(at + "the URDF has no fingertip (a leaf link with a sphere collider)");
    }
    try {
      scene->setup_results_.push_back(RunGraspSetup(body, *scene->contact_query_, spec.object.X_WO,
                                                    hand.setup, options.contact));
    } catch (const std::invalid_argument& e) {
      throw GraspSceneError(at + "grasp." + e.what());
    }
    const GraspSetupResult& result = scene->setup_results_.back();
    if (!result.AllInContact()) {
      std::ostringstream msg;
      msg << at << "grasp set-up (" << ToString(hand.setup.mode) << ") failed:";
      for (const FingerSetupResult& f : result.fingers) {
        if (f.status == FingerSetupStatus::kInContact || f.status == FingerSetupStatus::kFree) {
          continue;
        }
        msg << " finger '" << f.finger << "' " << ToString(f.status) << ": " << f.message << ";";
      }
      std::string text = msg.str();
      text.pop_back();
      throw GraspSceneError(text);
    }
  }

  scene->UpdateContacts(spec.object.X_WO);
  // Every finger that the set-up put in contact must be found by the contact test.
  for (int h = 0; h < scene->num_hands(); ++h) {
    for (const FingerSetupResult& f : scene->setup_results_[h].fingers) {
      if (f.status != FingerSetupStatus::kInContact) continue;
      bool found = false;
      for (const SceneContact& c : scene->contacts_) {
        found = found || (c.hand_index == h && c.finger == f.finger);
      }
      if (!found) {
        throw GraspSceneError(Prefix(spec) + "hand '" + spec.hands[h].name + "': finger '" +
                              f.finger + "' was set up in contact but the contact query misses it");
      }
    }
  }
  return scene;
}

std::string SceneJson(const GraspScene& scene) {
  const SceneSpec& spec = scene.spec();
  std::ostringstream out;
  out << "{\"hands\": [";
  for (int h = 0; h < scene.num_hands(); ++h) {
    const HandSpec& hand = spec.hands[h];
    out << (h ? ", " : "") << "{\"name\": " << JsonString(hand.name)
        << ", \"urdf\": " << JsonString(hand.urdf_path)
        << ", \"base_pose\": " << JsonPose(hand.X_WR) << ", \"joint_positions\": {";
    bool first = true;
    for (const auto& [joint, q] : scene.hand(h).JointPositionMap()) {
      out << (first ? "" : ", ") << JsonString(joint) << ": " << JsonNumber(q);
      first = false;
    }
    out << "}}";
  }
  out << "], \"object\": {\"shape\": " << JsonString(ToString(spec.object.shape)) << ", ";
  if (spec.object.shape == ObjectShape::kEllipsoid) {
    out << "\"semi_axes\": " << JsonArray(spec.object.semi_axes_m);
  } else {
    if (!spec.object.urdf.empty()) out << "\"urdf\": " << JsonString(spec.object.urdf) << ", ";
    out << "\"mesh_file\": " << JsonString(scene.object().source());
    if (!spec.object.collision_mesh_file.empty()) {
      out << ", \"collision_mesh_file\": " << JsonString(spec.object.collision_mesh_file);
    }
  }
  out << ", \"pose\": " << JsonPose(spec.object.X_WO)
      << ", \"mass_kg\": " << JsonNumber(spec.object.mass_kg) << "}}";
  return out.str();
}

gfo::GraspProblem ToGraspProblem(const GraspScene& scene, const GraspProblemOptions& options) {
  if (options.soft_gamma_m &&
      !(std::isfinite(*options.soft_gamma_m) && *options.soft_gamma_m >= 0)) {
    throw std::invalid_argument("GraspProblemOptions.soft_gamma_m: must be finite and >= 0");
  }
  gfo::GraspProblem problem;
  problem.mu = scene.spec().mu;
  problem.p_WRef = scene.p_WCom();
  problem.w_e.setZero();
  problem.w_e.head<3>() = scene.object().mass_kg() * scene.spec().gravity_W;
  for (const SceneContact& sc : scene.contacts()) {
    for (int j = 0; j < sc.tau_max.size(); ++j) {
      if (!(sc.tau_max[j] > 0)) {
        // The fault is in the URDF, so the message leads with that file.
        std::ostringstream msg;
        msg << scene.spec().hands[sc.hand_index].urdf_path << ": joint '" << sc.joints[j]
            << "': <limit effort> is " << sc.tau_max[j] << ", must be > 0 (tau_max of hand '"
            << sc.hand << "' in scenario '" << scene.spec().name
            << "'; supply it with effort_limits_nm)";
        throw GraspSceneError(msg.str());
      }
    }
    gfo::Contact c;
    c.hand = sc.hand;
    c.finger = sc.finger;
    c.p_WC = sc.p_WC;
    c.nhat_W = sc.nhat_W;
    c.J_WC = sc.J_WC;
    c.tau_max = sc.tau_max;
    c.joints = sc.joints;
    c.link = sc.link;
    c.tip_center_W = sc.tip_center_W;
    c.tip_radius_m = sc.tip_radius_m;
    if (options.soft_gamma_m) c.soft = gfo::SoftFinger{*options.soft_gamma_m, sc.Jr_W};
    problem.contacts.push_back(std::move(c));
  }
  problem.scene_json = SceneJson(scene);
  return problem;
}

}  // namespace bigrasp::physics
