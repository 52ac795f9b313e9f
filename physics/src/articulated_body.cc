#include "bigrasp/physics/articulated_body.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "bigrasp/physics/internal/bullet_eigen_conversions.h"

namespace bigrasp::physics {

using internal::ToBullet;
using internal::ToEigen;

const char* ToString(JointType type) {
  switch (type) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
    case JointType::kFixed:
      return "fixed";
  }
  return "unknown";
}

ArticulatedBody::ArticulatedBody(std::unique_ptr<btMultiBody> multibody,
                                 std::vector<LinkInfo> links, std::vector<JointInfo> joints,
                                 std::string source_path)
    : multibody_(std::move(multibody)),
      links_(std::move(links)),
      joints_(std::move(joints)),
      source_path_(std::move(source_path)) {
  if (!multibody_) throw std::invalid_argument("ArticulatedBody: null multibody");
  const int n = multibody_->getNumLinks();
  if (static_cast<int>(links_.size()) != n + 1 || static_cast<int>(joints_.size()) != n) {
    throw std::invalid_argument("ArticulatedBody: " + source_path_ +
                                ": link/joint tables do not match the multibody");
  }
  for (int i = -1; i < n; ++i) {
    const LinkInfo& info = links_[i + 1];
    if (info.index != i) throw std::invalid_argument("ArticulatedBody: link table out of order");
    if (!link_by_name_.emplace(info.name, i).second) {
      throw std::invalid_argument("ArticulatedBody: " + source_path_ + ": duplicate link '" +
                                  info.name + "'");
    }
  }
  dof_link_.assign(multibody_->getNumDofs(), -1);
  for (int i = 0; i < n; ++i) {
    const JointInfo& j = joints_[i];
    if (j.link_index != i) throw std::invalid_argument("ArticulatedBody: joint table out of order");
    joint_by_name_.emplace(j.name, i);
    if (j.dof_index >= 0) {
      if (j.dof_index >= static_cast<int>(dof_link_.size()) ||
          multibody_->getLink(i).m_dofOffset != j.dof_index) {
        throw std::invalid_argument("ArticulatedBody: dof index of joint '" + j.name +
                                    "' does not match Bullet's");
      }
      dof_link_[j.dof_index] = i;
    }
  }
  for (int k = 0; k < static_cast<int>(dof_link_.size()); ++k) {
    if (dof_link_[k] < 0) throw std::invalid_argument("ArticulatedBody: dof without a joint");
  }
}

ArticulatedBody::~ArticulatedBody() {
  RemoveFromWorld();
  // Members are destroyed in reverse order: limits, geometry, colliders, shapes, multibody.
  // The btMultiBody does not own its colliders; detach them so nothing dangles meanwhile.
  if (multibody_) {
    multibody_->setBaseCollider(nullptr);
    for (int i = 0; i < multibody_->getNumLinks(); ++i) multibody_->getLink(i).m_collider = nullptr;
  }
}

void ArticulatedBody::AddCollider(int link, std::unique_ptr<btMultiBodyLinkCollider> collider,
                                  std::vector<std::unique_ptr<btCollisionShape>> shapes,
                                  std::vector<LinkGeometry> geometries, bool placeholder) {
  if (world_) throw std::logic_error("ArticulatedBody::AddCollider: body is in a world");
  if (link < -1 || link >= num_links() || !collider) {
    throw std::invalid_argument("ArticulatedBody::AddCollider: bad link or collider");
  }
  const bool taken = link == -1 ? multibody_->getBaseCollider() != nullptr
                                : multibody_->getLink(link).m_collider != nullptr;
  if (taken) {
    throw std::invalid_argument("ArticulatedBody::AddCollider: link '" + LinkName(link) +
                                "' already has a collider");
  }
  if (link == -1) {
    multibody_->setBaseCollider(collider.get());
  } else {
    multibody_->getLink(link).m_collider = collider.get();
  }
  for (auto& s : shapes) shapes_.push_back(std::move(s));
  for (auto& g : geometries) geometries_.push_back(std::move(g));
  colliders_.push_back(std::move(collider));
  collider_link_.push_back(link);
  collider_placeholder_.push_back(placeholder);
}

void ArticulatedBody::AddLimitConstraint(std::unique_ptr<btMultiBodyJointLimitConstraint> limit) {
  if (world_) throw std::logic_error("ArticulatedBody::AddLimitConstraint: body is in a world");
  if (!limit) throw std::invalid_argument("ArticulatedBody::AddLimitConstraint: null");
  limits_.push_back(std::move(limit));
}

void ArticulatedBody::AddToWorld(btMultiBodyDynamicsWorld& world) {
  if (world_ == &world) return;
  if (world_ != nullptr) {
    throw std::logic_error("ArticulatedBody::AddToWorld: " + source_path_ +
                           " is already in another world");
  }
  world.addMultiBody(multibody_.get());
  const bool fixed = multibody_->hasFixedBase();
  for (std::size_t c = 0; c < colliders_.size(); ++c) {
    const bool static_root = fixed && collider_link_[c] == -1;
    int group =
        static_root ? int(btBroadphaseProxy::StaticFilter) : int(btBroadphaseProxy::DefaultFilter);
    int mask = static_root ? int(btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter)
                           : int(btBroadphaseProxy::AllFilter);
    if (collider_placeholder_[c]) group = mask = 0;  // never pairs with anything
    world.addCollisionObject(colliders_[c].get(), group, mask);
  }
  for (auto& limit : limits_) world.addMultiBodyConstraint(limit.get());
  world_ = &world;
  UpdateKinematics();
}

void ArticulatedBody::RemoveFromWorld() {
  if (world_ == nullptr) return;
  for (auto it = limits_.rbegin(); it != limits_.rend(); ++it) {
    world_->removeMultiBodyConstraint(it->get());
  }
  for (auto it = colliders_.rbegin(); it != colliders_.rend(); ++it) {
    world_->removeCollisionObject(it->get());
  }
  world_->removeMultiBody(multibody_.get());
  world_ = nullptr;
}

int ArticulatedBody::LinkIndex(const std::string& link) const {
  const auto it = link_by_name_.find(link);
  if (it == link_by_name_.end()) {
    throw std::out_of_range(source_path_ + ": no link named '" + link + "'");
  }
  return it->second;
}

const std::string& ArticulatedBody::LinkName(int link) const { return this->link(link).name; }

int ArticulatedBody::JointLinkIndex(const std::string& joint) const {
  const auto it = joint_by_name_.find(joint);
  if (it == joint_by_name_.end()) {
    throw std::out_of_range(source_path_ + ": no joint named '" + joint + "'");
  }
  return joints_[it->second].link_index;
}

int ArticulatedBody::JointDofIndex(const std::string& joint) const {
  const JointInfo& j = joints_[JointLinkIndex(joint)];
  if (j.dof_index < 0) {
    throw std::out_of_range(source_path_ + ": joint '" + joint + "' is fixed (no dof)");
  }
  return j.dof_index;
}

std::vector<std::string> ArticulatedBody::MovableJointNames() const {
  std::vector<std::string> names;
  names.reserve(dof_link_.size());
  for (int link : dof_link_) names.push_back(joints_[link].name);
  return names;
}

int ArticulatedBody::LinkDof(int link) const {
  if (link == -1) return -1;
  if (link < -1 || link >= num_links()) throw std::out_of_range("ArticulatedBody: bad link index");
  return joints_[link].dof_index;
}

int ArticulatedBody::num_dofs() const { return multibody_->getNumDofs(); }
int ArticulatedBody::num_links() const { return multibody_->getNumLinks(); }

const LinkInfo& ArticulatedBody::link(int index) const {
  if (index < -1 || index >= num_links()) {
    throw std::out_of_range(source_path_ + ": link index " + std::to_string(index) +
                            " out of range");
  }
  return links_[index + 1];
}

Eigen::VectorXd ArticulatedBody::EffortLimits() const {
  Eigen::VectorXd effort(num_dofs());
  for (int k = 0; k < num_dofs(); ++k) effort[k] = joints_[dof_link_[k]].effort;
  return effort;
}

Eigen::VectorXd ArticulatedBody::GetJointPositions() const {
  Eigen::VectorXd q(num_dofs());
  for (int k = 0; k < num_dofs(); ++k) q[k] = multibody_->getJointPos(dof_link_[k]);
  return q;
}

Eigen::VectorXd ArticulatedBody::GetJointVelocities() const {
  Eigen::VectorXd qdot(num_dofs());
  for (int k = 0; k < num_dofs(); ++k) qdot[k] = multibody_->getJointVel(dof_link_[k]);
  return qdot;
}

void ArticulatedBody::SetJointPositions(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (q.size() != num_dofs()) {
    throw std::invalid_argument(source_path_ + ": SetJointPositions: got " +
                                std::to_string(q.size()) + " values for " +
                                std::to_string(num_dofs()) + " joints");
  }
  if (!q.allFinite()) {
    throw std::invalid_argument(source_path_ + ": SetJointPositions: non-finite position");
  }
  for (int k = 0; k < num_dofs(); ++k) multibody_->setJointPos(dof_link_[k], q[k]);
  UpdateKinematics();
}

void ArticulatedBody::SetJointPositions(const std::map<std::string, double>& q_by_name) {
  Eigen::VectorXd q = GetJointPositions();
  for (const auto& [name, value] : q_by_name) {
    const auto it = joint_by_name_.find(name);
    if (it == joint_by_name_.end()) {
      throw std::invalid_argument(source_path_ + ": SetJointPositions: no joint named '" + name +
                                  "'");
    }
    const int dof = joints_[it->second].dof_index;
    if (dof < 0) {
      throw std::invalid_argument(source_path_ + ": SetJointPositions: joint '" + name +
                                  "' is fixed");
    }
    q[dof] = value;
  }
  SetJointPositions(q);
}

void ArticulatedBody::SetJointVelocities(const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  if (qdot.size() != num_dofs() || !qdot.allFinite()) {
    throw std::invalid_argument(source_path_ + ": SetJointVelocities: need " +
                                std::to_string(num_dofs()) + " finite values");
  }
  for (int k = 0; k < num_dofs(); ++k) multibody_->setJointVel(dof_link_[k], qdot[k]);
}

std::map<std::string, double> ArticulatedBody::JointPositionMap() const {
  std::map<std::string, double> out;
  const Eigen::VectorXd q = GetJointPositions();
  for (int k = 0; k < num_dofs(); ++k) out[joints_[dof_link_[k]].name] = q[k];
  return out;
}

void ArticulatedBody::SetRootPose(const Eigen::Isometry3d& X_WR) {
  const Eigen::Isometry3d X_WC = X_WR * links_[0].X_LC;
  multibody_->setBaseWorldTransform(ToBullet(X_WC));
  UpdateKinematics();
}

Eigen::Isometry3d ArticulatedBody::X_WC(int link) const {
  if (link == -1) return ToEigen(multibody_->getBaseWorldTransform());
  this->link(link);  // range check
  // Bullet's cached kinematics (updated by setJointPos and by every step).
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = ToEigen(multibody_->localPosToWorld(link, btVector3(0, 0, 0)));
  btMatrix3x3 identity;
  identity.setIdentity();
  X.linear() = ToEigen(multibody_->localFrameToWorld(link, identity));
  return X;
}

Eigen::Isometry3d ArticulatedBody::X_WL(int link) const {
  return X_WC(link) * this->link(link).X_LC.inverse();
}

std::vector<LinkSphere> ArticulatedBody::Spheres() const {
  std::vector<LinkSphere> spheres;
  for (const LinkGeometry& g : geometries_) {
    if (g.shape != LinkGeometry::Shape::kSphere) continue;
    LinkSphere s;
    s.link = g.link;
    s.link_index = g.link_index;
    s.radius_m = g.radius_m;
    s.p_LS = g.X_LG.translation();
    spheres.push_back(s);
  }
  return spheres;
}

btMultiBodyLinkCollider* ArticulatedBody::Collider(int link) const {
  for (std::size_t c = 0; c < colliders_.size(); ++c) {
    if (collider_link_[c] == link && !collider_placeholder_[c]) return colliders_[c].get();
  }
  return nullptr;
}

std::vector<int> ArticulatedBody::ChainDofs(int link) const {
  this->link(link);  // range check
  std::vector<int> dofs;
  for (int i = link; i != -1; i = multibody_->getParent(i)) {
    if (joints_[i].dof_index >= 0) dofs.push_back(joints_[i].dof_index);
  }
  std::reverse(dofs.begin(), dofs.end());
  return dofs;
}

double ArticulatedBody::TotalMass() const {
  double m = 0.0;
  for (const LinkInfo& l : links_) m += l.mass_kg;
  return m;
}

void ArticulatedBody::UpdateKinematics() {
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  // Recomputes the collider world transforms from Bullet's per-link caches (which setJointPos
  // and the integrator keep current); also what the dynamics world does after each step.
  multibody_->updateCollisionObjectWorldTransforms(world_to_local, local_origin);
}

}  // namespace bigrasp::physics
