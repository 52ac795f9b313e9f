#include "bigrasp/plugin/hand_description.h"

#include <cmath>
#include <limits>
#include <set>

#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/physics/kinematics.h"

namespace bigrasp::plugin {
namespace {

using bigrasp::internal::Fail;

bool IsOneDof(const btMultibodyLink& link) {
  return link.m_jointType == btMultibodyLink::eRevolute ||
         link.m_jointType == btMultibodyLink::ePrismatic;
}

}  // namespace

bool HandDescription::IsValid(const btMultiBody& body, std::string* why) const {
  if (name.empty()) return Fail(why, "name: empty");
  if (fingertips.empty()) return Fail(why, "fingertips: empty");
  const int num_links = body.getNumLinks();
  const int num_dofs = body.getNumDofs();
  // The controller drives every dof with a scalar law, so every joint must be one-dof or fixed.
  for (int i = 0; i < num_links; ++i) {
    const btMultibodyLink& link = body.getLink(i);
    if (!IsOneDof(link) && link.m_jointType != btMultibodyLink::eFixed) {
      return Fail(why, "body: link " + std::to_string(i) +
                           " has a joint that is neither revolute, prismatic nor fixed");
    }
  }
  if (tau_max.size() != num_dofs) {
    return Fail(why, "tau_max: has " + std::to_string(tau_max.size()) + " entries, the body has " +
                         std::to_string(num_dofs) + " dofs");
  }
  for (int k = 0; k < num_dofs; ++k) {
    if (!(tau_max[k] > 0.0)) return Fail(why, "tau_max[" + std::to_string(k) + "]: must be > 0");
  }
  std::set<std::string> fingers;
  for (size_t t = 0; t < fingertips.size(); ++t) {
    const FingertipDescription& tip = fingertips[t];
    const std::string at = "fingertips[" + std::to_string(t) + "]";
    if (tip.finger.empty()) return Fail(why, at + ".finger: empty");
    if (!fingers.insert(tip.finger).second) {
      return Fail(why, at + ".finger: '" + tip.finger + "' appears twice");
    }
    if (tip.link < 0 || tip.link >= num_links) {
      return Fail(why, at + ".link: " + std::to_string(tip.link) + " is not a link index in [0, " +
                           std::to_string(num_links) + ")");
    }
    if (!(std::isfinite(tip.radius_m) && tip.radius_m > 0.0)) {
      return Fail(why, at + ".radius_m: must be finite and > 0");
    }
    if (!tip.p_LcS.allFinite()) return Fail(why, at + ".p_LcS: not finite");
    if (tip.dofs.empty()) return Fail(why, at + ".dofs: empty");
    if (!tip.joint_names.empty() && tip.joint_names.size() != tip.dofs.size()) {
      return Fail(why, at + ".joint_names: needs one name per dof, or none");
    }
    std::set<int> seen;
    for (size_t d = 0; d < tip.dofs.size(); ++d) {
      const std::string dat = at + ".dofs[" + std::to_string(d) + "]";
      const int dof = tip.dofs[d];
      if (dof < 0 || dof >= num_dofs) return Fail(why, dat + ": out of range");
      if (!seen.insert(dof).second) return Fail(why, dat + ": repeated");
      bool on_chain = false;
      for (int i = tip.link; i != -1; i = body.getParent(i)) {
        const btMultibodyLink& link = body.getLink(i);
        on_chain = on_chain || (IsOneDof(link) && link.m_dofOffset == dof);
      }
      if (!on_chain) {
        return Fail(why, dat + ": dof " + std::to_string(dof) +
                             " is not a joint on the chain from the base to link " +
                             std::to_string(tip.link));
      }
    }
  }
  return true;
}

HandDescription DescribeHand(const physics::ArticulatedBody& body, const std::string& name) {
  HandDescription d;
  d.name = name;
  d.tau_max = body.EffortLimits();
  for (int k = 0; k < d.tau_max.size(); ++k) {
    // A URDF without <limit effort> gives 0; keep it unclamped here, the problem builder rejects
    // it for a fingertip joint with a message naming the joint.
    if (!(d.tau_max[k] > 0.0)) d.tau_max[k] = std::numeric_limits<double>::infinity();
  }
  for (const physics::Fingertip& tip : physics::FindFingertips(body)) {
    FingertipDescription f;
    f.finger = tip.finger;
    f.link = tip.link_index;
    f.link_name = tip.link;
    f.radius_m = tip.radius_m;
    // Bullet's link frame is the centre-of-mass frame C: p_CS = X_LC^-1 p_LS.
    f.p_LcS = body.link(tip.link_index).X_LC.inverse() * tip.p_LS;
    f.dofs = tip.dofs;
    f.joint_names = tip.joints;
    d.fingertips.push_back(std::move(f));
  }
  return d;
}

}  // namespace bigrasp::plugin
