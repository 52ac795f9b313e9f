#include "bigrasp/physics/contact_measurement.h"

#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "bigrasp/physics/internal/bullet_eigen_conversions.h"

namespace bigrasp::physics {
namespace {

using internal::ToEigen;

}  // namespace

bool ContactMeasurementOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(contact_distance_tolerance_m) && contact_distance_tolerance_m >= 0.0)) {
    if (why != nullptr) *why = "contact_distance_tolerance_m: must be finite and >= 0";
    return false;
  }
  return true;
}

ContactMeasurement::ContactMeasurement(const btCollisionObject& object,
                                       const std::vector<std::pair<const btMultiBody*, int>>& links,
                                       const ContactMeasurementOptions& options)
    : object_(&object), links_(links), options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ContactMeasurementOptions." + why);
  for (size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].first == nullptr) {
      throw std::invalid_argument("ContactMeasurement: links[" + std::to_string(i) +
                                  "]: null multibody");
    }
    if (!index_of_link_.emplace(links_[i], static_cast<int>(i)).second) {
      throw std::invalid_argument("ContactMeasurement: links[" + std::to_string(i) +
                                  "]: tracked twice");
    }
  }
}

StepContacts ContactMeasurement::Measure(btDispatcher& dispatcher, double mu, double dt) const {
  if (!(std::isfinite(mu) && mu >= 0.0)) {
    throw std::invalid_argument("ContactMeasurement::Measure: mu must be finite and >= 0");
  }
  if (!(std::isfinite(dt) && dt > 0.0)) {
    throw std::invalid_argument("ContactMeasurement::Measure: dt must be finite and > 0");
  }
  StepContacts out;
  out.contacts.resize(links_.size());
  std::vector<Eigen::Vector3d> weighted_point_sum(links_.size(), Eigen::Vector3d::Zero());
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    const bool object_is_a = manifold->getBody0() == object_;
    if (!object_is_a && manifold->getBody1() != object_) continue;
    const btCollisionObject* other = object_is_a ? manifold->getBody1() : manifold->getBody0();
    const btMultiBodyLinkCollider* collider = btMultiBodyLinkCollider::upcast(other);
    int index = -1;
    if (collider != nullptr) {
      const auto it = index_of_link_.find({collider->m_multiBody, collider->m_link});
      if (it != index_of_link_.end()) index = it->second;
    }
    // Bullet's impulses act on body A along +n_B (and +d1, +d2); the object gets the opposite
    // when it is body B.
    const double sign = object_is_a ? 1.0 : -1.0;
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& pt = manifold->getContactPoint(p);
      if (index < 0) {
        out.untracked_contact = out.untracked_contact || pt.m_appliedImpulse > 0.0;
        continue;
      }
      MeasuredContact& c = out.contacts[index];
      ++c.num_points;
      c.combined_friction = pt.m_combinedFriction;
      const btVector3 impulse = pt.m_appliedImpulse * pt.m_normalWorldOnB +
                                pt.m_appliedImpulseLateral1 * pt.m_lateralFrictionDir1 +
                                pt.m_appliedImpulseLateral2 * pt.m_lateralFrictionDir2;
      c.force_W += (sign / dt) * ToEigen(impulse);
      if (pt.getDistance() <= options_.contact_distance_tolerance_m) c.present = true;
      if (pt.m_appliedImpulse > 0.0) {
        const double lateral = std::hypot(pt.m_appliedImpulseLateral1, pt.m_appliedImpulseLateral2);
        const double u = mu > 0.0 ? lateral / (mu * pt.m_appliedImpulse)
                                  : (lateral > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
        c.utilization = std::max(c.utilization, u);
        const btVector3& p_B = object_is_a ? pt.m_localPointA : pt.m_localPointB;
        weighted_point_sum[index] += pt.m_appliedImpulse * ToEigen(p_B);
        c.normal_impulse_Ns += pt.m_appliedImpulse;
      }
    }
  }
  for (size_t i = 0; i < links_.size(); ++i) {
    MeasuredContact& c = out.contacts[i];
    if (c.normal_impulse_Ns > 0.0) c.p_B_mean = weighted_point_sum[i] / c.normal_impulse_Ns;
  }
  return out;
}

}  // namespace bigrasp::physics
