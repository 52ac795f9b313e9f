#include "bigrasp/gfo/grasp_problem.h"

#include <cmath>
#include <sstream>

#include "bigrasp/gfo/internal/fail.h"

namespace bigrasp::gfo {
namespace {

using bigrasp::internal::Fail;

template <typename Derived>
bool AllFinite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

}  // namespace

Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

int GraspProblem::num_joints() const {
  int total = 0;
  for (const Contact& c : contacts) total += c.num_joints();
  return total;
}

std::vector<std::string> GraspProblem::HandNames() const {
  std::vector<std::string> names;
  for (const Contact& c : contacts) {
    bool seen = false;
    for (const std::string& n : names) seen = seen || n == c.hand;
    if (!seen) names.push_back(c.hand);
  }
  return names;
}

Eigen::MatrixXd GraspProblem::GraspMatrix() const {
  Eigen::MatrixXd G(6, 3 * num_contacts());
  for (int i = 0; i < num_contacts(); ++i) {
    G.block<3, 3>(0, 3 * i).setIdentity();
    G.block<3, 3>(3, 3 * i) = Skew(contacts[i].p_WC - p_WRef);
  }
  return G;
}

bool GraspProblem::IsValid(std::string* why) const {
  if (!std::isfinite(mu)) return Fail(why, "mu: not finite");
  if (mu < 0) return Fail(why, "mu: must be >= 0 (0 is a frictionless grasp)");
  if (!AllFinite(p_WRef)) return Fail(why, "reference_point: not finite");
  if (!AllFinite(w_e)) return Fail(why, "wrench: not finite");
  if (!(friction_margin >= 0.0 && friction_margin < 1.0))
    return Fail(why, "friction_margin: must be in [0, 1)");
  if (!(min_normal_force_N >= 0.0 && std::isfinite(min_normal_force_N)))
    return Fail(why, "min_normal_force: must be finite and >= 0 (N)");
  if (contacts.empty()) return Fail(why, "contacts: no contacts");
  for (int i = 0; i < num_contacts(); ++i) {
    const Contact& c = contacts[i];
    std::ostringstream at;
    at << "contacts[" << i << "].";
    const std::string p = at.str();
    if (c.hand.empty()) return Fail(why, p + "hand: empty name");
    if (!AllFinite(c.p_WC)) return Fail(why, p + "point: not finite");
    if (!AllFinite(c.nhat_W)) return Fail(why, p + "normal: not finite");
    const double len = c.nhat_W.norm();
    if (len < 1e-12) return Fail(why, p + "normal: zero length");
    if (std::abs(len - 1.0) > 1e-6) return Fail(why, p + "normal: not unit length");
    if (c.J_WC.cols() == 0) return Fail(why, p + "jacobian: no joint columns");
    if (!AllFinite(c.J_WC)) return Fail(why, p + "jacobian: not finite");
    if (c.tau_max.size() != c.J_WC.cols())
      return Fail(why, p + "tau_max: needs one entry per jacobian column");
    if (!AllFinite(c.tau_max)) return Fail(why, p + "tau_max: not finite");
    if ((c.tau_max.array() <= 0).any()) return Fail(why, p + "tau_max: must be > 0");
    if (!c.joints.empty() && static_cast<int>(c.joints.size()) != c.num_joints())
      return Fail(why, p + "joints: needs one name per jacobian column");
    if (c.soft) {
      if (!std::isfinite(c.soft->gamma_m) || c.soft->gamma_m < 0)
        return Fail(why, p + "soft.gamma: must be finite and >= 0");
      if (c.soft->Jr_W.cols() != c.J_WC.cols())
        return Fail(why, p + "soft.rotational_jacobian: needs as many columns as jacobian");
      if (!AllFinite(c.soft->Jr_W)) return Fail(why, p + "soft.rotational_jacobian: not finite");
    }
  }
  return true;
}

}  // namespace bigrasp::gfo
