#include "bigrasp/gfo/random_problem.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>

#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/gfo/internal/math_constants.h"

namespace bigrasp::gfo {

using bigrasp::internal::Fail;

namespace {

using bigrasp::internal::kPi;

// std::uniform_real_distribution is implementation-defined; this map of the
// (fully specified) mt19937_64 output is not, so seeds reproduce everywhere.
class UniformSource {
 public:
  explicit UniformSource(std::uint64_t seed) : engine_(seed) {}
  double Uniform(double lo, double hi) {
    const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;  // [0, 1)
    return lo + (hi - lo) * u;
  }

 private:
  std::mt19937_64 engine_;
};

std::string HandName(int h) {
  if (h == 0) return "left";
  if (h == 1) return "right";
  return "hand" + std::to_string(h);
}

// A unit vector orthogonal to n (n unit), rotated by angle about n.
Eigen::Vector3d Perpendicular(const Eigen::Vector3d& n, double angle) {
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = n.cross(helper).normalized();
  return Eigen::AngleAxisd(angle, n) * u;
}

}  // namespace

bool RandomProblemOptions::IsValid(std::string* why) const {
  if (num_contacts < 1) return Fail(why, "num_contacts: must be >= 1");
  if (num_hands < 1) return Fail(why, "num_hands: must be >= 1");
  if (joints_per_finger < 1) return Fail(why, "joints_per_finger: must be >= 1");
  if (!semi_axes_m.allFinite() || (semi_axes_m.array() <= 0).any())
    return Fail(why, "semi_axes_m: must be finite and > 0");
  if (!std::isfinite(mu) || mu < 0) return Fail(why, "mu: must be finite and >= 0");
  if (!std::isfinite(weight_N)) return Fail(why, "weight_N: not finite");
  if (!std::isfinite(tau_max_Nm) || tau_max_Nm <= 0) return Fail(why, "tau_max_Nm: must be > 0");
  if (!std::isfinite(azimuth_spread_rad) || azimuth_spread_rad < 0)
    return Fail(why, "azimuth_spread_rad: must be finite and >= 0");
  if (!std::isfinite(elevation_spread_rad) || elevation_spread_rad < 0 ||
      elevation_spread_rad >= kPi / 2)
    return Fail(why, "elevation_spread_rad: must be in [0, pi/2)");
  if (!std::isfinite(link_length_m) || link_length_m <= 0)
    return Fail(why, "link_length_m: must be > 0");
  return true;
}

GraspProblem MakeRandomBimanualProblem(const RandomProblemOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("RandomProblemOptions: " + why);
  UniformSource rng(options.seed);
  const Eigen::Vector3d& axes = options.semi_axes_m;

  GraspProblem problem;
  problem.mu = options.mu;
  problem.p_WRef.setZero();
  problem.w_e << 0, 0, -options.weight_N, 0, 0, 0;

  const int per_hand = options.num_contacts / options.num_hands;
  const int extra = options.num_contacts % options.num_hands;
  for (int h = 0; h < options.num_hands; ++h) {
    const int count = per_hand + (h < extra ? 1 : 0);
    const double hand_azimuth = kPi + 2.0 * kPi * h / options.num_hands;
    for (int k = 0; k < count; ++k) {
      const double azimuth = hand_azimuth + rng.Uniform(-1, 1) * options.azimuth_spread_rad;
      const double elevation = rng.Uniform(-1, 1) * options.elevation_spread_rad;
      Contact c;
      c.hand = HandName(h);
      c.finger = "f" + std::to_string(k);
      c.p_WC = Eigen::Vector3d(axes.x() * std::cos(elevation) * std::cos(azimuth),
                               axes.y() * std::cos(elevation) * std::sin(azimuth),
                               axes.z() * std::sin(elevation));
      // Outward normal of x'A x = 1 is A p; the finger pushes inward.
      const Eigen::Vector3d outward = c.p_WC.cwiseQuotient(axes.cwiseProduct(axes));
      c.nhat_W = -outward.normalized();

      // Revolute chain ending at the contact: flexion axis e perpendicular to the
      // normal; the distal link points roughly along the normal (the tip pushes),
      // and each more proximal link is bent back by the joint's flexion angle.
      const Eigen::Vector3d e_flex = Perpendicular(c.nhat_W, rng.Uniform(0, 2 * kPi));
      const int num_flex = options.joints_per_finger == 1 ? 1 : options.joints_per_finger - 1;
      Eigen::Vector3d d = Eigen::AngleAxisd(rng.Uniform(-0.4, 0.4), e_flex) * c.nhat_W;
      Eigen::Vector3d o = c.p_WC;
      std::vector<Eigen::Vector3d> flex_origins(num_flex);
      for (int j = num_flex - 1; j >= 0; --j) {
        o -= options.link_length_m * d;
        flex_origins[j] = o;
        d = Eigen::AngleAxisd(-rng.Uniform(0.2, 0.8), e_flex) * d;
      }
      c.J_WC.resize(3, options.joints_per_finger);
      int col = 0;
      if (options.joints_per_finger > 1) {
        // Abduction at the base, perpendicular to the flexion axis and the proximal link.
        const Eigen::Vector3d proximal =
            (flex_origins.size() > 1 ? flex_origins[1] : c.p_WC) - flex_origins[0];
        const Eigen::Vector3d a_abd = e_flex.cross(proximal).normalized();
        c.J_WC.col(col++) = a_abd.cross(c.p_WC - flex_origins[0]);
      }
      for (int j = 0; j < num_flex; ++j) c.J_WC.col(col++) = e_flex.cross(c.p_WC - flex_origins[j]);
      c.tau_max = Eigen::VectorXd::Constant(options.joints_per_finger, options.tau_max_Nm);
      problem.contacts.push_back(std::move(c));
    }
  }
  return problem;
}

}  // namespace bigrasp::gfo
