#pragma once

#include <limits>
#include <optional>
#include <string>

#include "bigrasp/gfo/grasp_problem.h"

namespace bigrasp::gfo {

/// Where the characteristic length L that scales torques came from.
enum class LengthSource {
  kOption,         ///< QualityOptions::characteristic_length_m
  kObjectRadius,   ///< QualityOptions::object_radius_m (the object's largest radius from p_WRef)
  kContactRadius,  ///< max_i |p_WC,i - p_WRef| (no object radius was given)
};
const char* ToString(LengthSource s);  ///< "option" | "object_radius" | "contact_radius"

/// Options for ComputeGraspQuality(). Defaults are what `bigrasp solve` reports.
struct QualityOptions {
  /// Edges k of each linearised friction cone. Edge j of contact i is the force
  /// nhat_W + mu (cos(2 pi j / k) t1 + sin(2 pi j / k) t2), with t1, t2 the tangent basis of
  /// internal::TangentBasis: the polygon is inscribed in the exact cone.
  int friction_edges = 8;
  /// Include the soft-finger moment |m_n| <= gamma f_n of contacts that have soft-finger
  /// data (Contact::soft with gamma_m > 0). Off: every contact is a hard point contact.
  bool soft_finger_moment = true;
  /// Characteristic length L (m): wrenches are scaled to [f; moment / L]. Unset: the object's
  /// radius when object_radius_m is set, otherwise the largest contact distance from p_WRef.
  std::optional<double> characteristic_length_m;
  /// The object's largest distance from p_WRef (m), when the caller knows the object's shape.
  std::optional<double> object_radius_m;
  bool compute_linf = true;            ///< the L-infinity epsilon (a Minkowski sum)
  bool compute_torque_limited = true;  ///< the torque-limited epsilon (a Minkowski sum)
  /// The Minkowski-sum epsilons (L-infinity, torque-limited) are bracketed by branch and
  /// bound on the support function; it stops when (upper - lower) <= support_rel_tol * upper.
  double support_rel_tol = 1e-3;
  /// Cap on the cells the branch and bound evaluates; at the cap the bracket is wider (both
  /// ends are reported).
  int max_support_cells = 50000;
  /// Compute the Minkowski sums' epsilons exactly from qhull's hull of the sum instead. Exact,
  /// but the hull's facet count grows steeply with the contacts (seconds at 4 contacts).
  bool exact_sums = false;
  /// exact_sums: largest number of candidate points one Minkowski-sum step may hand to
  /// qhull; a step that would exceed it leaves that metric NaN and says so.
  int max_hull_points = 2000000;

  /// False, with a one-line reason in *why, for edges < 3, a tolerance outside (0, 1), a
  /// cap below its minimum, or a set length or radius that is not finite and > 0.
  bool IsValid(std::string* why) const;
};

enum class QualityStatus {
  kOk,              ///< every requested metric computed (force closure or not)
  kNumericalError,  ///< qhull failed on a full-rank wrench set, or a Minkowski sum was too large
};
const char* ToString(QualityStatus s);  ///< "ok" | "numerical_error"

/// Analytic grasp quality of a GraspProblem's contacts (the load w_e is not used).
///
/// Wrench coordinates are w = [f; moment about p_WRef / L]. Contact i's primitive wrenches
/// are the cone edges e_ij with unit normal force, w_ij = [e_ij; (p_i - c) x e_ij / L]; a soft
/// finger doubles them to w_ij +- [0; gamma_i nhat_i / L].
/// - epsilon_l1: Ferrari-Canny epsilon of W_L1 = conv(union_ij w_ij) (total normal force <= 1).
/// - epsilon_linf: Ferrari-Canny epsilon of W_Linf = sum_i conv({0} u {w_ij}_j) (Minkowski
///   sum; every contact's normal force <= 1). epsilon = min over unit u of the support
///   function h(u) = sum_i max_j u . v_ij; a branch and bound over directions brackets it:
///   epsilon_linf is h at the best direction found (an upper bound, attained), and
///   epsilon_linf_lower a certified lower bound.
/// - volume_l1: the 6-volume of W_L1 (dimensionless).
/// - epsilon_torque_limited (N): epsilon of W_tau = sum_i {[f; ((p_i - c) x f + nhat_i m) / L]
///   : (f, m) in the linearised cone, |J_i' f + Jr_i' nhat_i m| <= tau_max_i}: the wrenches the
///   joint torque limits can produce. Each contact's set is a polytope; its vertices come from
///   qhull's halfspace intersection, and W_tau is the Minkowski sum of those polytopes,
///   bracketed like epsilon_linf. Force closure of W_tau is decided exactly (qhull).
/// Epsilon is the distance from the origin to the nearest facet of the hull, -1 when the origin
/// is not strictly inside it (no force closure), GraspIt!'s convention.
struct GraspQuality {
  QualityStatus status = QualityStatus::kNumericalError;
  std::string message;         ///< detail of a failure or of a metric left NaN; empty when ok
  bool force_closure = false;  ///< the origin is strictly inside W_L1 (so also inside W_Linf)
  double epsilon_l1 = std::numeric_limits<double>::quiet_NaN();
  double epsilon_linf = std::numeric_limits<double>::quiet_NaN();
  double epsilon_linf_lower = std::numeric_limits<double>::quiet_NaN();  ///< certified bound
  double volume_l1 = std::numeric_limits<double>::quiet_NaN();
  bool torque_limited_force_closure = false;  ///< the origin is strictly inside W_tau
  double epsilon_torque_limited = std::numeric_limits<double>::quiet_NaN();        ///< (N)
  double epsilon_torque_limited_lower = std::numeric_limits<double>::quiet_NaN();  ///< (N)
  double characteristic_length_m = std::numeric_limits<double>::quiet_NaN();
  LengthSource length_source = LengthSource::kContactRadius;
  int friction_edges = 0;
  int soft_contacts = 0;  ///< contacts whose soft-finger moment entered the wrench sets
  int support_cells = 0;  ///< directions the branch and bound evaluated (both sums)

  std::string BriefReport() const;  ///< one line: force closure and every epsilon
};

/// Computes the metrics of GraspQuality with qhull. A grasp whose wrench set is
/// rank-deficient (e.g. an antipodal pinch without torsion) is force_closure = false with
/// epsilon -1 and volume 0, not an error. Invalid problem or options throw
/// std::invalid_argument with a one-line message naming the field; so does a default
/// characteristic length of 0 (every contact at p_WRef and no object radius).
GraspQuality ComputeGraspQuality(const GraspProblem& problem, const QualityOptions& options = {});

namespace internal {
/// The tangent basis (t1, t2) of a unit normal n used for the cone edges: t1 = unit(z x n), or
/// unit(x x n) when |z x n| < 0.1; t2 = n x t1.
void TangentBasis(const Eigen::Vector3d& n, Eigen::Vector3d* t1, Eigen::Vector3d* t2);
}  // namespace internal

}  // namespace bigrasp::gfo
