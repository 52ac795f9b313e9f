#include "bigrasp/physics/grasp_setup.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/gfo/internal/math_constants.h"
#include "bigrasp/gfo/internal/parse_by_name.h"
#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/contact_query.h"
#include "bigrasp/physics/kinematics.h"

namespace bigrasp::physics {
namespace {

using bigrasp::internal::Fail;
using bigrasp::internal::kPi;

std::string Mm(double metres) {
  std::ostringstream out;
  out << std::showpos << std::fixed << std::setprecision(3) << metres * 1e3 << " mm";
  return out.str();
}

Eigen::VectorXd Clamp(const Eigen::VectorXd& q, const Eigen::VectorXd& lower,
                      const Eigen::VectorXd& upper) {
  return q.cwiseMax(lower).cwiseMin(upper);
}

// Signed distance of the fingertip sphere at the hand's current configuration.
SphereContact QueryTip(const ArticulatedBody& hand, const Fingertip& tip,
                       const ContactQuery& object, const Eigen::Isometry3d& X_WO,
                       const ContactQueryOptions& contact_options) {
  return object.Query(X_WO, TipCenter_W(hand, tip), tip.radius_m, contact_options);
}

// Surface point and outward normal of a target, object frame, with the crease rule applied;
// *shift is how far the rule moved the point (m).
SurfaceProjection ResolveTarget(const ContactQuery& object, const ContactTarget& target,
                                const CreaseClearance& creases, double* shift) {
  SurfaceProjection projection;
  if (target.kind == ContactTarget::Kind::kPoint) {
    projection = object.ProjectToSurface(target.p_O);
  } else {
    const Eigen::Vector3d p_OS = object.SurfacePoint(target.azimuth_rad, target.elevation_rad);
    projection = object.ProjectToSurface(p_OS);
    // SurfacePoint is on the surface already; keep it exactly and take the normal there.
    projection.p_OS = p_OS;
  }
  const CreasePlacement placed = object.PlaceOffCreases(projection.p_OS, creases);
  *shift = placed.shift_m;
  if (placed.shift_m == 0.0) return projection;
  // The normal at the new point: on the surface, the (pseudo-)normal of its feature.
  SurfaceProjection moved = object.ProjectToSurface(placed.p_OS);
  moved.p_OS = placed.p_OS;
  moved.signed_distance_m = projection.signed_distance_m;
  return moved;
}

// One damped least-squares run from the hand's current configuration. Moves only
// tip.dofs; returns the final residual |c - c_target| (m).
double DampedLeastSquares(ArticulatedBody& hand, const Fingertip& tip,
                          const Eigen::Vector3d& c_target_W, const Eigen::VectorXd& lower,
                          const Eigen::VectorXd& upper, const InverseKinematicsOptions& options,
                          int* iterations) {
  const int k = static_cast<int>(tip.dofs.size());
  Eigen::VectorXd q = hand.GetJointPositions();
  double residual = (c_target_W - TipCenter_W(hand, tip)).norm();
  const double lambda2 = options.damping_m * options.damping_m;
  for (int it = 0; it < options.max_iterations && residual > options.tolerance_m; ++it) {
    ++*iterations;
    const Eigen::Vector3d c_W = TipCenter_W(hand, tip);
    const Eigen::Vector3d e = c_target_W - c_W;
    Eigen::Matrix3Xd J = PointJacobian(hand, tip.link_index, c_W, tip.dofs);
    // Active set: a joint resting on a limit whose descent direction points out
    // of the range is frozen for this step, so the others take up the motion.
    const Eigen::VectorXd g = J.transpose() * e;
    for (int j = 0; j < k; ++j) {
      const int d = tip.dofs[j];
      const double span = 1e-9;  // rad: "on the limit" after clamping, well below any step
      if ((q[d] <= lower[d] + span && g[j] < 0) || (q[d] >= upper[d] - span && g[j] > 0)) {
        J.col(j).setZero();
      }
    }
    const Eigen::Matrix3d A = J * J.transpose() + lambda2 * Eigen::Matrix3d::Identity();
    Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > options.max_step_rad) dq *= options.max_step_rad / largest;
    for (int j = 0; j < k; ++j) q[tip.dofs[j]] += dq[j];
    q = Clamp(q, lower, upper);
    hand.SetJointPositions(q);
    const double next = (c_target_W - TipCenter_W(hand, tip)).norm();
    // A vanishing step that no longer reduces the residual is a stationary point
    // of the damped problem (target out of reach, or held by a joint limit).
    if (next > residual - 1e-12 && largest < 1e-10) {
      residual = next;
      break;
    }
    residual = next;
  }
  return residual;
}

// Surface sample points of a collision primitive, in its geometry frame G.
std::vector<Eigen::Vector3d> SurfaceSamples(const LinkGeometry& g) {
  std::vector<Eigen::Vector3d> points;
  auto rings = [&](double radius, double z0, double z1) {
    const int n_rings = std::max(2, static_cast<int>(std::ceil((z1 - z0) / (0.5 * radius))) + 1);
    for (int i = 0; i < n_rings; ++i) {
      const double z = z0 + (z1 - z0) * i / (n_rings - 1);
      for (int k = 0; k < 16; ++k) {
        const double a = 2 * kPi * k / 16;
        points.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
      }
    }
  };
  switch (g.shape) {
    case LinkGeometry::Shape::kSphere:
      break;  // handled exactly by the caller
    case LinkGeometry::Shape::kCylinder: {
      const double h = 0.5 * g.length_m;
      rings(g.radius_m, -h, h);
      // End faces: the centre and a half-radius ring.
      for (double z : {-h, h}) {
        points.emplace_back(0, 0, z);
        for (int k = 0; k < 8; ++k) {
          const double a = 2 * kPi * k / 8;
          points.emplace_back(0.5 * g.radius_m * std::cos(a), 0.5 * g.radius_m * std::sin(a), z);
        }
      }
      break;
    }
    case LinkGeometry::Shape::kCapsule: {
      const double h = 0.5 * g.length_m;
      rings(g.radius_m, -h, h);
      for (double z : {-h, h}) {
        for (int j = 1; j <= 3; ++j) {  // hemispherical caps: three latitude rings and the pole
          const double polar = 0.5 * kPi * j / 4;
          const double rr = g.radius_m * std::cos(polar);
          const double dz = (z > 0 ? 1 : -1) * g.radius_m * std::sin(polar);
          for (int k = 0; k < 16; ++k) {
            const double a = 2 * kPi * k / 16;
            points.emplace_back(rr * std::cos(a), rr * std::sin(a), z + dz);
          }
        }
        points.emplace_back(0, 0, z + (z > 0 ? 1 : -1) * g.radius_m);
      }
      break;
    }
    case LinkGeometry::Shape::kBox: {
      const Eigen::Vector3d h = 0.5 * g.box_size_m;
      for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const int nu = std::max(2, static_cast<int>(std::ceil(2 * h[u] / 2.5e-3)) + 1);
        const int nv = std::max(2, static_cast<int>(std::ceil(2 * h[v] / 2.5e-3)) + 1);
        for (double side : {-1.0, 1.0}) {
          for (int i = 0; i < nu; ++i) {
            for (int j = 0; j < nv; ++j) {
              Eigen::Vector3d p;
              p[axis] = side * h[axis];
              p[u] = -h[u] + 2 * h[u] * i / (nu - 1);
              p[v] = -h[v] + 2 * h[v] * j / (nv - 1);
              points.push_back(p);
            }
          }
        }
      }
      break;
    }
    case LinkGeometry::Shape::kConvexMesh:
      points = g.vertices_G;
      break;
  }
  return points;
}

// Clearance of every link of the finger chain except the tip sphere; sets *link
// to the name of the closest one.
double FingerClearance(const ArticulatedBody& hand, const Fingertip& tip,
                       const ContactQuery& object, const Eigen::Isometry3d& X_WO,
                       std::string* closest) {
  double best = std::numeric_limits<double>::infinity();
  std::set<int> links;
  for (int dof : tip.dofs) {
    for (const JointInfo& j : hand.joints()) {
      if (j.dof_index == dof) links.insert(j.link_index);
    }
  }
  // Fixed links between the last joint and the tip (the tip link itself).
  for (int l = tip.link_index; l >= 0 && links.count(l) == 0; l = hand.link(l).parent_index) {
    links.insert(l);
  }
  for (int l : links) {
    const double d = l == tip.link_index
                         ? LinkClearance(hand, l, object, X_WO, /*skip_spheres=*/true, &tip)
                         : LinkClearance(hand, l, object, X_WO, /*skip_spheres=*/false);
    if (d < best) {
      best = d;
      *closest = hand.LinkName(l);
    }
  }
  return best;
}

}  // namespace

double LinkClearance(const ArticulatedBody& hand, int link, const ContactQuery& object,
                     const Eigen::Isometry3d& X_WO, bool skip_spheres, const Fingertip* covering) {
  // Points within the covering sphere (to 1 um, above the float rounding of STL vertices) are
  // at least as far from the object as the sphere is.
  constexpr double kCoveredSlack_m = 1e-6;
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Isometry3d X_OL = X_WO.inverse() * hand.X_WL(link);
  for (const LinkGeometry& g : hand.Geometries()) {
    if (g.link_index != link) continue;
    const Eigen::Isometry3d X_OG = X_OL * g.X_LG;
    if (g.shape == LinkGeometry::Shape::kSphere) {
      if (skip_spheres) continue;
      best = std::min(best, object.SurfaceDistance(X_OG.translation()) - g.radius_m);
      continue;
    }
    for (const Eigen::Vector3d& p_G : SurfaceSamples(g)) {
      if (covering != nullptr && covering->link_index == link &&
          (g.X_LG * p_G - covering->p_LS).norm() <= covering->radius_m + kCoveredSlack_m) {
        continue;
      }
      best = std::min(best, object.SurfaceDistance(X_OG * p_G));
    }
  }
  return best;
}

const char* ToString(GraspSetupMode mode) {
  switch (mode) {
    case GraspSetupMode::kJointPositions:
      return "joint_positions";
    case GraspSetupMode::kAutoClose:
      return "auto_close";
    case GraspSetupMode::kContactTargets:
      return "contact_targets";
  }
  return "?";
}

bool ParseGraspSetupMode(const std::string& s, GraspSetupMode* mode) {
  return bigrasp::internal::ParseByName(
      s,
      {GraspSetupMode::kJointPositions, GraspSetupMode::kAutoClose,
       GraspSetupMode::kContactTargets},
      mode);
}

const char* ToString(FingerSetupStatus status) {
  switch (status) {
    case FingerSetupStatus::kInContact:
      return "in_contact";
    case FingerSetupStatus::kNoContact:
      return "no_contact";
    case FingerSetupStatus::kPenetrating:
      return "penetrating";
    case FingerSetupStatus::kUnreachable:
      return "unreachable";
    case FingerSetupStatus::kFree:
      return "free";
    case FingerSetupStatus::kLinkCollision:
      return "link_collision";
  }
  return "?";
}

ContactTarget ContactTarget::Point(const Eigen::Vector3d& p_O) {
  ContactTarget t;
  t.kind = Kind::kPoint;
  t.p_O = p_O;
  return t;
}

ContactTarget ContactTarget::Angles(double azimuth_rad, double elevation_rad) {
  ContactTarget t;
  t.kind = Kind::kAngles;
  t.azimuth_rad = azimuth_rad;
  t.elevation_rad = elevation_rad;
  return t;
}

bool AutoCloseOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(step_rad) && step_rad > 0))
    return Fail(why, "auto_close.step_rad: must be > 0");
  if (!(std::isfinite(max_travel_rad) && max_travel_rad >= step_rad)) {
    return Fail(why, "auto_close.max_travel_rad: must be >= step_rad");
  }
  if (!(std::isfinite(tolerance_m) && tolerance_m > 0)) {
    return Fail(why, "auto_close.tolerance_m: must be > 0");
  }
  if (max_travel_rad / step_rad > kMaxCoarseSteps) {
    std::ostringstream out;
    out << "auto_close.step_rad: max_travel_rad / step_rad = " << max_travel_rad / step_rad
        << " coarse steps, more than " << kMaxCoarseSteps;
    return Fail(why, out.str());
  }
  return true;
}

bool InverseKinematicsOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(damping_m) && damping_m >= 0)) return Fail(why, "ik.damping_m: must be >= 0");
  if (max_iterations < 1 || max_iterations > kMaxIterations) {
    return Fail(why, "ik.max_iterations: must be in [1, " + std::to_string(kMaxIterations) + "]");
  }
  if (!(std::isfinite(tolerance_m) && tolerance_m > 0))
    return Fail(why, "ik.tolerance_m: must be > 0");
  if (!(std::isfinite(max_step_rad) && max_step_rad > 0)) {
    return Fail(why, "ik.max_step_rad: must be > 0");
  }
  if (!(std::isfinite(max_residual_m) && max_residual_m >= tolerance_m)) {
    return Fail(why, "ik.max_residual_m: must be >= ik.tolerance_m");
  }
  if (num_seeds < 1 || num_seeds > kMaxSeeds) {
    return Fail(why, "ik.num_seeds: must be in [1, " + std::to_string(kMaxSeeds) + "]");
  }
  return true;
}

bool GraspSetup::IsValid(std::string* why) const {
  for (const auto& [joint, q] : joint_positions) {
    if (!std::isfinite(q)) return Fail(why, "joint_positions." + joint + ": not finite");
  }
  for (const auto& [finger, target] : targets) {
    const bool finite =
        target.kind == ContactTarget::Kind::kPoint
            ? target.p_O.allFinite()
            : std::isfinite(target.azimuth_rad) && std::isfinite(target.elevation_rad);
    if (!finite) return Fail(why, "targets." + finger + ": not finite");
  }
  for (const auto& [finger, direction] : close_directions) {
    double norm2 = 0.0;
    for (const auto& [joint, d] : direction) {
      if (!std::isfinite(d))
        return Fail(why, "close_directions." + finger + "." + joint + ": not finite");
      norm2 += d * d;
    }
    if (!(norm2 > 0)) return Fail(why, "close_directions." + finger + ": zero direction");
  }
  if (mode != GraspSetupMode::kContactTargets && !targets.empty()) {
    return Fail(why, "targets: only for mode contact_targets");
  }
  if (mode != GraspSetupMode::kAutoClose && !close_directions.empty()) {
    return Fail(why, "close_directions: only for mode auto_close");
  }
  std::set<std::string> seen;
  for (const std::string& f : fingers) {
    if (!seen.insert(f).second) return Fail(why, "fingers: '" + f + "' listed twice");
  }
  if (!(std::isfinite(max_penetration_m) && max_penetration_m >= 0)) {
    return Fail(why, "max_penetration_m: must be >= 0");
  }
  std::string detail;
  if (!auto_close.IsValid(&detail)) return Fail(why, detail);
  if (!ik.IsValid(&detail)) return Fail(why, detail);
  if (!creases.IsValid(&detail)) return Fail(why, detail);
  return true;
}

bool GraspSetupResult::AllInContact() const {
  for (const FingerSetupResult& f : fingers) {
    if (f.status != FingerSetupStatus::kInContact && f.status != FingerSetupStatus::kFree) {
      return false;
    }
  }
  return true;
}

std::string GraspSetupResult::Summary() const {
  std::ostringstream out;
  for (size_t i = 0; i < fingers.size(); ++i) {
    const FingerSetupResult& f = fingers[i];
    if (i > 0) out << "; ";
    out << f.finger << ": " << ToString(f.status) << " (d=" << Mm(f.signed_distance_m);
    if (f.residual_m > 0) out << ", residual " << Mm(f.residual_m);
    out << ")";
  }
  return out.str();
}

void JointLimits(const ArticulatedBody& hand, Eigen::VectorXd* lower, Eigen::VectorXd* upper) {
  const double inf = std::numeric_limits<double>::infinity();
  lower->setConstant(hand.num_dofs(), -inf);
  upper->setConstant(hand.num_dofs(), inf);
  for (const JointInfo& joint : hand.joints()) {
    if (joint.dof_index < 0 || !joint.has_position_limits) continue;
    (*lower)[joint.dof_index] = joint.lower;
    (*upper)[joint.dof_index] = joint.upper;
  }
}

FingerSetupResult AutoCloseFinger(ArticulatedBody& hand, const Fingertip& tip,
                                  const ContactQuery& object, const Eigen::Isometry3d& X_WO,
                                  const Eigen::Ref<const Eigen::VectorXd>& direction_dofs,
                                  const AutoCloseOptions& options,
                                  const ContactQueryOptions& contact_options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  if (direction_dofs.size() != hand.num_dofs()) {
    throw std::invalid_argument("auto-close direction: expected " +
                                std::to_string(hand.num_dofs()) + " entries");
  }
  const double norm = direction_dofs.norm();
  if (!(std::isfinite(norm) && norm > 0)) {
    throw std::invalid_argument("auto-close direction of finger " + tip.finger +
                                ": zero or not finite");
  }
  const Eigen::VectorXd d = direction_dofs / norm;
  Eigen::VectorXd lower, upper;
  JointLimits(hand, &lower, &upper);
  const Eigen::VectorXd q0 = hand.GetJointPositions();

  FingerSetupResult result;
  result.finger = tip.finger;
  auto distance_at = [&](double s) {
    hand.SetJointPositions(Clamp(q0 + s * d, lower, upper));
    ++result.iterations;
    return QueryTip(hand, tip, object, X_WO, contact_options).signed_distance_m;
  };

  double s_lo = 0.0;
  double d_lo = distance_at(0.0);
  if (d_lo <= 0.0) {
    // The pre-grasp already touches: no closing needed, or it is inside the object.
    result.signed_distance_m = d_lo;
    if (d_lo >= -options.tolerance_m) {
      result.status = FingerSetupStatus::kInContact;
      result.message = "touches at the pre-grasp";
    } else {
      result.status = FingerSetupStatus::kPenetrating;
      result.message = "pre-grasp is already " + Mm(-d_lo) + " inside the object";
    }
    return result;
  }

  // Coarse search for the first step whose distance is <= 0.
  double s_hi = -1.0;
  Eigen::VectorXd q_prev = Clamp(q0, lower, upper);
  while (s_lo < options.max_travel_rad) {
    const double s = std::min(s_lo + options.step_rad, options.max_travel_rad);
    const Eigen::VectorXd q = Clamp(q0 + s * d, lower, upper);
    const bool stuck = (q - q_prev).cwiseAbs().maxCoeff() == 0.0;  // every joint at its limit
    const double dist = distance_at(s);
    if (dist <= 0.0) {
      s_hi = s;
      break;
    }
    if (stuck) break;
    s_lo = s;
    d_lo = dist;
    q_prev = q;
  }
  if (s_hi < 0.0) {
    hand.SetJointPositions(Clamp(q0 + s_lo * d, lower, upper));
    result.status = FingerSetupStatus::kNoContact;
    result.signed_distance_m = d_lo;
    result.message = "closed to its joint limits without touching; " + Mm(d_lo) + " left";
    return result;
  }

  // Bisection on s: the tip distance is continuous in s, positive at s_lo and
  // <= 0 at s_hi. Stop as soon as it lies in [-tolerance, 0].
  double s_best = s_hi;
  double d_best = distance_at(s_hi);
  for (int i = 0; i < AutoCloseOptions::kMaxBisections && d_best < -options.tolerance_m; ++i) {
    const double s_mid = 0.5 * (s_lo + s_hi);
    if (s_mid <= s_lo || s_mid >= s_hi) break;  // bracket exhausted in double precision
    const double dist = distance_at(s_mid);
    if (dist > 0.0) {
      s_lo = s_mid;
    } else {
      s_hi = s_mid;
      s_best = s_mid;
      d_best = dist;
    }
  }
  hand.SetJointPositions(Clamp(q0 + s_best * d, lower, upper));
  result.signed_distance_m = d_best;
  result.link_clearance_m = FingerClearance(hand, tip, object, X_WO, &result.closest_link);
  if (d_best >= -options.tolerance_m && result.link_clearance_m <= 0.0) {
    result.status = FingerSetupStatus::kLinkCollision;
    result.message = "the tip touches, but link " + result.closest_link + " touches too (" +
                     Mm(result.link_clearance_m) + ")";
  } else if (d_best >= -options.tolerance_m) {
    result.status = FingerSetupStatus::kInContact;
    result.message = "closed " + std::to_string(s_best) + " rad to contact";
  } else {
    // Only possible if the distance jumps (the tip enters a thin part between two samples).
    result.status = FingerSetupStatus::kPenetrating;
    result.message = "bisection could not bring the penetration below " + Mm(options.tolerance_m);
  }
  return result;
}

FingerSetupResult ReachContactTarget(ArticulatedBody& hand, const Fingertip& tip,
                                     const ContactQuery& object, const Eigen::Isometry3d& X_WO,
                                     const ContactTarget& target,
                                     const InverseKinematicsOptions& options,
                                     const ContactQueryOptions& contact_options,
                                     const CreaseClearance& creases) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  if (!creases.IsValid(&why)) throw std::invalid_argument(why);
  double crease_shift = 0.0;
  const SurfaceProjection surface = ResolveTarget(object, target, creases, &crease_shift);
  const Eigen::Vector3d p_WT = X_WO * surface.p_OS;
  const Eigen::Vector3d c_target_W = X_WO * (surface.p_OS + tip.radius_m * surface.nhat_O_out);

  Eigen::VectorXd lower, upper;
  JointLimits(hand, &lower, &upper);
  const Eigen::VectorXd q_start = Clamp(hand.GetJointPositions(), lower, upper);
  // Seed 0 is the start pose; seed k >= 1 is the k-th point of a Halton sequence
  // (bases 2, 3, 5, 7, ...) over the finger's joint box: deterministic and evenly
  // spread, so a target reachable in several ways is found in a clear way too.
  // Joints without limits keep the start value.
  auto seed_pose = [&](int k) {
    Eigen::VectorXd q = q_start;
    if (k == 0) return q;
    static constexpr int kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29};
    for (size_t j = 0; j < tip.dofs.size(); ++j) {
      const int dof = tip.dofs[j];
      if (!std::isfinite(lower[dof]) || !std::isfinite(upper[dof])) continue;
      const int base = kPrimes[j % 10];
      double f = 1.0, h = 0.0;
      for (int i = k; i > 0; i /= base) {
        f /= base;
        h += f * (i % base);
      }
      q[dof] = lower[dof] + h * (upper[dof] - lower[dof]);
    }
    return q;
  };

  FingerSetupResult result;
  result.finger = tip.finger;
  result.crease_shift_m = crease_shift;
  // Seeds are tried in order until one reaches the tolerance with no other link
  // of the finger touching the object; otherwise the best one is kept, ranked
  // by (reached within max_residual_m and clear, then residual).
  double best = std::numeric_limits<double>::infinity();
  bool best_ok = false;
  double best_clearance = -std::numeric_limits<double>::infinity();
  std::string best_link;
  Eigen::VectorXd q_best = q_start;
  for (int seed = 0; seed < options.num_seeds; ++seed) {
    hand.SetJointPositions(seed_pose(seed));
    const double residual =
        DampedLeastSquares(hand, tip, c_target_W, lower, upper, options, &result.iterations);
    std::string link;
    const double clearance = FingerClearance(hand, tip, object, X_WO, &link);
    const bool ok = residual <= options.max_residual_m && clearance > 0.0;
    if ((ok && !best_ok) || (ok == best_ok && residual < best)) {
      best = residual;
      best_ok = ok;
      best_clearance = clearance;
      best_link = link;
      q_best = hand.GetJointPositions();
    }
    if (ok && residual <= options.tolerance_m) break;
  }
  hand.SetJointPositions(q_best);
  result.residual_m = best;
  result.link_clearance_m = best_clearance;
  result.closest_link = best_link;

  const SphereContact contact = QueryTip(hand, tip, object, X_WO, contact_options);
  result.signed_distance_m = contact.signed_distance_m;
  std::ostringstream msg;
  if (best > options.max_residual_m) {
    result.status = FingerSetupStatus::kUnreachable;
    msg << "cannot reach its target: the tip centre stays " << Mm(best)
        << " from where it must be (tip " << Mm(contact.signed_distance_m)
        << " from the surface) after " << result.iterations << " IK iterations";
  } else if (contact.signed_distance_m < -contact_options.contact_tolerance_m) {
    // On a convex surface the sphere at p + r n touches only at p; on a concave
    // one tighter than the tip it overlaps elsewhere.
    result.status = FingerSetupStatus::kPenetrating;
    msg << "reaches the target but overlaps the object by " << Mm(-contact.signed_distance_m)
        << " (surface concave at the tip's scale?)";
  } else if (!contact.in_contact) {
    result.status = FingerSetupStatus::kNoContact;
    msg << "reached the target but FCL reports " << Mm(contact.signed_distance_m) << " gap";
  } else if (best_clearance <= 0.0) {
    result.status = FingerSetupStatus::kLinkCollision;
    msg << "the tip is on target but link " << best_link << " touches the object ("
        << Mm(best_clearance) << ")";
  } else {
    result.status = FingerSetupStatus::kInContact;
    msg << "on target, residual " << Mm(best) << ", contact " << Mm((contact.p_WC - p_WT).norm())
        << " from the target point";
    if (crease_shift > 0.0) {
      msg << ", which lies " << Mm(crease_shift) << " off the target's surface point, away from"
          << " a crease";
    }
  }
  result.message = msg.str();
  return result;
}

GraspSetupResult RunGraspSetup(ArticulatedBody& hand, const ContactQuery& object,
                               const Eigen::Isometry3d& X_WO, const GraspSetup& setup,
                               const ContactQueryOptions& contact_options) {
  std::string why;
  if (!setup.IsValid(&why)) throw std::invalid_argument(why);
  const std::vector<Fingertip> tips = FindFingertips(hand);

  // Start configuration: 0 clamped into the limits, then the named joints.
  Eigen::VectorXd lower, upper;
  JointLimits(hand, &lower, &upper);
  Eigen::VectorXd q = Clamp(Eigen::VectorXd::Zero(hand.num_dofs()), lower, upper);
  for (const auto& [joint, value] : setup.joint_positions) {
    int dof = -1;
    try {
      dof = hand.JointDofIndex(joint);
    } catch (const std::out_of_range&) {
      throw std::invalid_argument("joint_positions." + joint + ": no movable joint of that name");
    }
    if (value < lower[dof] - 1e-12 || value > upper[dof] + 1e-12) {
      std::ostringstream msg;
      msg << "joint_positions." << joint << ": " << value << " rad outside the limits ["
          << lower[dof] << ", " << upper[dof] << "]";
      throw std::invalid_argument(msg.str());
    }
    q[dof] = value;
  }
  hand.SetJointPositions(q);
  // The palm (and any other link outside every finger chain) must not touch.
  {
    std::set<int> finger_links;
    for (const Fingertip& t : tips) {
      for (int l = t.link_index; l >= 0; l = hand.link(l).parent_index) finger_links.insert(l);
    }
    for (int l = -1; l < hand.num_links(); ++l) {
      if (finger_links.count(l) != 0) continue;
      const double clearance = LinkClearance(hand, l, object, X_WO, /*skip_spheres=*/false);
      if (clearance <= 0.0) {
        throw std::invalid_argument("base_pose: link " + hand.LinkName(l) +
                                    " touches the object (" + Mm(clearance) +
                                    "); move the hand away");
      }
    }
  }

  auto find_tip = [&](const std::string& finger, const std::string& field) -> const Fingertip& {
    for (const Fingertip& t : tips) {
      if (t.finger == finger) return t;
    }
    std::string names;
    for (const Fingertip& t : tips) names += (names.empty() ? "" : ", ") + t.finger;
    throw std::invalid_argument(field + ": no finger '" + finger + "' (fingers: " + names + ")");
  };
  std::set<std::string> required;
  for (const std::string& f : setup.fingers) required.insert(find_tip(f, "fingers").finger);
  if (setup.fingers.empty()) {
    for (const Fingertip& t : tips) required.insert(t.finger);
  }
  for (const auto& [finger, target] : setup.targets) find_tip(finger, "targets");
  for (const auto& [finger, direction] : setup.close_directions)
    find_tip(finger, "close_directions");

  // A dof shared by several fingers (e.g. a wrist) is never moved by one finger's
  // set-up, so the fingers stay independent and the order does not matter.
  std::map<int, int> dof_users;
  for (const Fingertip& t : tips) {
    for (int dof : t.dofs) ++dof_users[dof];
  }

  GraspSetupResult result;
  for (const Fingertip& full_tip : tips) {
    Fingertip tip = full_tip;
    tip.dofs.clear();
    tip.joints.clear();
    for (size_t j = 0; j < full_tip.dofs.size(); ++j) {
      if (dof_users[full_tip.dofs[j]] == 1) {
        tip.dofs.push_back(full_tip.dofs[j]);
        tip.joints.push_back(full_tip.joints[j]);
      }
    }
    FingerSetupResult finger;
    finger.finger = tip.finger;
    if (required.count(tip.finger) == 0) {
      finger.status = FingerSetupStatus::kFree;
      finger.signed_distance_m =
          QueryTip(hand, tip, object, X_WO, contact_options).signed_distance_m;
      finger.message = "not required to touch";
      result.fingers.push_back(finger);
      continue;
    }
    switch (setup.mode) {
      case GraspSetupMode::kJointPositions: {
        const SphereContact c = QueryTip(hand, tip, object, X_WO, contact_options);
        finger.signed_distance_m = c.signed_distance_m;
        if (c.signed_distance_m < -setup.max_penetration_m) {
          finger.status = FingerSetupStatus::kPenetrating;
          finger.message = "the given joint angles put the tip " + Mm(-c.signed_distance_m) +
                           " inside the object";
        } else if (!c.in_contact) {
          finger.status = FingerSetupStatus::kNoContact;
          finger.message = "the given joint angles leave the tip " + Mm(c.signed_distance_m) +
                           " from the object";
        } else {
          finger.link_clearance_m = FingerClearance(hand, tip, object, X_WO, &finger.closest_link);
          if (finger.link_clearance_m <= 0.0) {
            finger.status = FingerSetupStatus::kLinkCollision;
            finger.message = "the tip touches, but link " + finger.closest_link + " touches too (" +
                             Mm(finger.link_clearance_m) + ")";
          } else {
            finger.status = FingerSetupStatus::kInContact;
            finger.message = "in contact at the given joint angles";
          }
        }
        break;
      }
      case GraspSetupMode::kAutoClose: {
        Eigen::VectorXd direction = Eigen::VectorXd::Zero(hand.num_dofs());
        const auto named = setup.close_directions.find(tip.finger);
        if (named != setup.close_directions.end()) {
          for (const auto& [joint, value] : named->second) {
            const auto it = std::find(tip.joints.begin(), tip.joints.end(), joint);
            if (it == tip.joints.end()) {
              throw std::invalid_argument("close_directions." + tip.finger + "." + joint +
                                          ": not a joint of that finger");
            }
            direction[tip.dofs[it - tip.joints.begin()]] = value;
          }
        } else {
          // Default: flex every joint of the chain but its first (abduction).
          for (size_t j = 1; j < tip.dofs.size(); ++j) direction[tip.dofs[j]] = 1.0;
          if (tip.dofs.size() == 1) direction[tip.dofs[0]] = 1.0;
        }
        finger =
            AutoCloseFinger(hand, tip, object, X_WO, direction, setup.auto_close, contact_options);
        // The bisected contact must also be what the scene's contact test sees.
        if (finger.status == FingerSetupStatus::kInContact &&
            finger.signed_distance_m > contact_options.contact_tolerance_m) {
          finger.status = FingerSetupStatus::kNoContact;
        }
        break;
      }
      case GraspSetupMode::kContactTargets: {
        const auto target = setup.targets.find(tip.finger);
        if (target == setup.targets.end()) {
          throw std::invalid_argument("targets." + tip.finger +
                                      ": missing (every finger that must touch needs a target)");
        }
        finger = ReachContactTarget(hand, tip, object, X_WO, target->second, setup.ik,
                                    contact_options, setup.creases);
        break;
      }
    }
    result.fingers.push_back(finger);
  }
  result.joint_positions = hand.JointPositionMap();
  return result;
}

}  // namespace bigrasp::physics
