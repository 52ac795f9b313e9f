#include "bigrasp/plugin/grasp_attachment.h"

#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <cmath>
#include <stdexcept>
#include <utility>

#include "attached_hand.h"
#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/physics/internal/bullet_eigen_conversions.h"
#include "bigrasp/physics/kinematics.h"

namespace bigrasp::plugin {
namespace {

using bigrasp::internal::Fail;
using physics::internal::ToEigen;

AttachResult Error(AttachStatus status, const std::string& message) {
  AttachResult r;
  r.status = status;
  r.message = message;
  return r;
}

WorldProblem ProblemError(ProblemStatus status, const std::string& message) {
  WorldProblem p;
  p.status = status;
  p.message = message;
  return p;
}

}  // namespace

bool AttachmentOptions::IsValid(std::string* why) const {
  std::string sub;
  if (!contact.IsValid(&sub)) return Fail(why, "contact." + sub);
  if (mu && !(std::isfinite(*mu) && *mu >= 0.0)) return Fail(why, "mu: must be finite and >= 0");
  if (soft_gamma_m && !(std::isfinite(*soft_gamma_m) && *soft_gamma_m >= 0.0)) {
    return Fail(why, "soft_gamma_m: must be finite and >= 0");
  }
  return true;
}

const char* ToString(AttachStatus status) {
  switch (status) {
    case AttachStatus::kOk:
      return "ok";
    case AttachStatus::kInvalidInput:
      return "invalid_input";
    case AttachStatus::kLoadFailed:
      return "load_failed";
    case AttachStatus::kSetupFailed:
      return "setup_failed";
  }
  return "?";
}

const char* ToString(ProblemStatus status) {
  switch (status) {
    case ProblemStatus::kOk:
      return "ok";
    case ProblemStatus::kNotReady:
      return "not_ready";
    case ProblemStatus::kNoContacts:
      return "no_contacts";
    case ProblemStatus::kBadFriction:
      return "bad_friction";
    case ProblemStatus::kInvalid:
      return "invalid";
  }
  return "?";
}

GraspAttachment::GraspAttachment(btMultiBodyDynamicsWorld& world, const AttachmentOptions& options)
    : world_(&world), options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("AttachmentOptions." + why);
}

GraspAttachment::~GraspAttachment() {
  // A controller still enabled is a use error; never throw from a destructor, take out what we
  // added regardless (the controller's own destructor restores the callbacks).
  controller_active_ = false;
  Detach();
}

AttachResult GraspAttachment::AddAttachedHand(std::unique_ptr<AttachedHand> hand) {
  for (const auto& h : hands_) {
    if (h->description().name == hand->description().name) {
      return Error(AttachStatus::kInvalidInput,
                   "hand '" + hand->description().name + "': a hand of that name is attached");
    }
    if (&h->body() == &hand->body()) {
      return Error(AttachStatus::kInvalidInput,
                   "hand '" + hand->description().name + "': that btMultiBody is attached");
    }
  }
  hands_.push_back(std::move(hand));
  AttachResult r;
  r.hand_index = static_cast<int>(hands_.size()) - 1;
  return r;
}

AttachResult GraspAttachment::AddUrdfHand(const std::string& name, const std::string& urdf_path,
                                          const UrdfHandOptions& options) {
  if (controller_active_) {
    return Error(AttachStatus::kInvalidInput, "AddUrdfHand: disable the controller first");
  }
  if (name.empty()) return Error(AttachStatus::kInvalidInput, "AddUrdfHand: empty hand name");
  for (const auto& h : hands_) {
    if (h->description().name == name) {
      return Error(AttachStatus::kInvalidInput,
                   "hand '" + name + "': a hand of that name is attached");
    }
  }
  if (options.setup && !has_object()) {
    return Error(AttachStatus::kInvalidInput,
                 "hand '" + name + "': a grasp set-up needs the object attached first");
  }
  std::unique_ptr<physics::ArticulatedBody> body;
  try {
    body = physics::LoadUrdf(urdf_path, options.load);
  } catch (const std::invalid_argument& e) {
    return Error(AttachStatus::kInvalidInput, "hand '" + name + "': " + e.what());
  } catch (const std::exception& e) {
    return Error(AttachStatus::kLoadFailed, "hand '" + name + "': " + e.what());
  }
  std::optional<physics::GraspSetupResult> setup_result;
  try {
    if (!options.joint_positions.empty()) body->SetJointPositions(options.joint_positions);
    if (options.setup) {
      setup_result =
          physics::RunGraspSetup(*body, *contact_query_, X_WO(), *options.setup, options_.contact);
    }
  } catch (const std::exception& e) {
    return Error(AttachStatus::kInvalidInput, "hand '" + name + "': " + e.what());
  }
  if (setup_result && !setup_result->AllInContact()) {
    AttachResult r = Error(AttachStatus::kSetupFailed,
                           "hand '" + name + "': grasp set-up failed: " + setup_result->Summary());
    r.setup = setup_result;
    return r;
  }
  if (physics::FindFingertips(*body).empty()) {
    return Error(AttachStatus::kInvalidInput,
                 "hand '" + name + "': " + urdf_path +
                     " has no fingertip (a leaf link with a sphere collider)");
  }
  body->AddToWorld(*world_);
  AttachResult r = AddAttachedHand(MakeUrdfHand(std::move(body), name));
  r.setup = setup_result;
  return r;
}

AttachResult GraspAttachment::AddHand(btMultiBody& body, const HandDescription& description) {
  if (controller_active_) {
    return Error(AttachStatus::kInvalidInput, "AddHand: disable the controller first");
  }
  std::string why;
  if (!description.IsValid(body, &why)) {
    return Error(AttachStatus::kInvalidInput, "hand '" + description.name + "': " + why);
  }
  return AddAttachedHand(MakeUserHand(body, description));
}

AttachResult GraspAttachment::SetObject(btRigidBody& body, const physics::ObjectModel& model) {
  if (controller_active_) {
    return Error(AttachStatus::kInvalidInput, "SetObject: disable the controller first");
  }
  if (!(body.getInvMass() > 0.0)) {
    return Error(AttachStatus::kInvalidInput,
                 "SetObject: the rigid body is static or kinematic (inverse mass 0)");
  }
  object_rigid_ = &body;
  object_multibody_ = nullptr;
  object_model_ = &model;
  contact_query_ = std::make_unique<physics::ContactQuery>(model);
  return AttachResult();
}

AttachResult GraspAttachment::SetObject(btMultiBody& body, const physics::ObjectModel& model) {
  if (controller_active_) {
    return Error(AttachStatus::kInvalidInput, "SetObject: disable the controller first");
  }
  if (body.hasFixedBase() || !(body.getBaseMass() > 0.0)) {
    return Error(AttachStatus::kInvalidInput,
                 "SetObject: the multibody's base must be floating with a positive mass");
  }
  object_rigid_ = nullptr;
  object_multibody_ = &body;
  object_model_ = &model;
  contact_query_ = std::make_unique<physics::ContactQuery>(model);
  return AttachResult();
}

void GraspAttachment::SetExternalWrench(const gfo::Vector6d& w_W) {
  if (!w_W.allFinite()) throw std::invalid_argument("SetExternalWrench: not finite");
  external_wrench_W_ = w_W;
}

void GraspAttachment::Detach() {
  if (controller_active_) {
    throw std::logic_error("GraspAttachment::Detach: disable the GraspController first");
  }
  for (auto& hand : hands_) hand->RemoveFromWorld();
  hands_.clear();
  object_rigid_ = nullptr;
  object_multibody_ = nullptr;
  object_model_ = nullptr;
  contact_query_.reset();
}

const std::string& GraspAttachment::hand_name(int i) const { return hand(i).description().name; }
btMultiBody& GraspAttachment::hand_body(int i) const { return hand(i).body(); }
const HandDescription& GraspAttachment::hand_description(int i) const {
  return hand(i).description();
}
physics::ArticulatedBody* GraspAttachment::urdf_hand(int i) const { return hand(i).articulated(); }

AttachedHand& GraspAttachment::hand(int i) const {
  if (i < 0 || i >= num_hands()) {
    throw std::out_of_range("GraspAttachment: hand index " + std::to_string(i) + " out of range");
  }
  return *hands_[i];
}

const physics::ObjectModel& GraspAttachment::object_model() const {
  if (object_model_ == nullptr) throw std::logic_error("GraspAttachment: no object attached");
  return *object_model_;
}

const physics::ContactQuery& GraspAttachment::contact_query() const {
  if (!contact_query_) throw std::logic_error("GraspAttachment: no object attached");
  return *contact_query_;
}

Eigen::Isometry3d GraspAttachment::X_WO() const {
  const physics::ObjectModel& model = object_model();
  const btTransform X_WB = object_rigid_ != nullptr ? object_rigid_->getWorldTransform()
                                                    : object_multibody_->getBaseWorldTransform();
  return model.ObjectPoseFromBodyPose(ToEigen(X_WB));
}

const btCollisionObject* GraspAttachment::object_collision_object() const {
  object_model();
  if (object_rigid_ != nullptr) return object_rigid_;
  return object_multibody_->getBaseCollider();
}

double GraspAttachment::object_mass_kg() const {
  object_model();
  if (object_rigid_ != nullptr) return 1.0 / object_rigid_->getInvMass();
  return object_multibody_->getBaseMass();
}

gfo::Vector6d GraspAttachment::Load() const {
  object_model();
  const Eigen::Vector3d g_W = object_rigid_ != nullptr ? ToEigen(object_rigid_->getGravity())
                                                       : ToEigen(world_->getGravity());
  gfo::Vector6d w = external_wrench_W_;
  w.head<3>() += object_mass_kg() * g_W;
  return w;
}

WorldProblem GraspAttachment::CurrentProblem() const {
  if (hands_.empty()) return ProblemError(ProblemStatus::kNotReady, "no hand attached");
  if (!has_object()) return ProblemError(ProblemStatus::kNotReady, "no object attached");
  WorldProblem out;
  out.X_WO = X_WO();
  const btCollisionObject* object = object_collision_object();
  const double object_friction = object != nullptr ? object->getFriction() : 1.0;
  std::optional<double> bullet_mu;
  gfo::GraspProblem& problem = out.problem;
  problem.p_WRef = out.X_WO * object_model_->p_OCom();
  problem.w_e = Load();
  for (int h = 0; h < num_hands(); ++h) {
    const AttachedHand& hand = *hands_[h];
    const HandDescription& d = hand.description();
    for (int t = 0; t < static_cast<int>(d.fingertips.size()); ++t) {
      const FingertipDescription& tip = d.fingertips[t];
      const Eigen::Vector3d c_W = hand.TipCenter_W(t);
      const physics::SphereContact sc =
          contact_query_->Query(out.X_WO, c_W, tip.radius_m, options_.contact);
      if (!sc.in_contact) continue;
      gfo::Contact c;
      c.hand = d.name;
      c.finger = tip.finger;
      c.p_WC = sc.p_WC;
      c.nhat_W = sc.nhat_W;
      c.J_WC = hand.PointJacobian(tip.link, sc.p_WC, tip.dofs);
      c.tau_max.resize(static_cast<int>(tip.dofs.size()));
      for (size_t k = 0; k < tip.dofs.size(); ++k) {
        c.tau_max[k] = d.tau_max[tip.dofs[k]];
        if (!std::isfinite(c.tau_max[k])) {
          const std::string joint = tip.joint_names.empty() ? "dof " + std::to_string(tip.dofs[k])
                                                            : "joint '" + tip.joint_names[k] + "'";
          return ProblemError(ProblemStatus::kInvalid,
                              "hand '" + d.name + "': " + joint + " has no torque limit (tau_max)");
        }
      }
      c.joints = tip.joint_names;
      c.link = tip.link_name;
      c.tip_center_W = c_W;
      c.tip_radius_m = tip.radius_m;
      if (options_.soft_gamma_m) {
        c.soft = gfo::SoftFinger{*options_.soft_gamma_m, hand.AngularJacobian(tip.link, tip.dofs)};
      }
      // Bullet's default combine rule: the product of the two colliders' coefficients.
      const btCollisionObject* collider = hand.Collider(tip.link);
      const double tip_mu = (collider != nullptr ? collider->getFriction() : 1.0) * object_friction;
      if (!options_.mu) {
        if (bullet_mu && std::abs(*bullet_mu - tip_mu) > 1e-12 * std::max(1.0, tip_mu)) {
          return ProblemError(ProblemStatus::kBadFriction,
                              "hand '" + d.name + "' finger '" + tip.finger +
                                  "': Bullet friction product " + std::to_string(tip_mu) +
                                  " differs from the other fingertips' " +
                                  std::to_string(*bullet_mu) + "; set AttachmentOptions::mu");
        }
        bullet_mu = tip_mu;
      }
      ContactSource source;
      source.hand = h;
      source.fingertip = t;
      source.link = tip.link;
      source.dofs = tip.dofs;
      source.signed_distance_m = sc.signed_distance_m;
      out.sources.push_back(std::move(source));
      problem.contacts.push_back(std::move(c));
    }
  }
  if (problem.contacts.empty()) {
    return ProblemError(ProblemStatus::kNoContacts, "no fingertip touches the object");
  }
  problem.mu = options_.mu ? *options_.mu : *bullet_mu;
  std::string why;
  if (!problem.IsValid(&why)) return ProblemError(ProblemStatus::kInvalid, why);
  out.status = ProblemStatus::kOk;
  return out;
}

WorldSolve GraspAttachment::Solve(const gfo::SolveOptions& options) const {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("SolveOptions." + why);
  WorldSolve out;
  out.problem = CurrentProblem();
  if (out.problem.ok()) out.solution = gfo::Solve(out.problem.problem, options);
  return out;
}

}  // namespace bigrasp::plugin
