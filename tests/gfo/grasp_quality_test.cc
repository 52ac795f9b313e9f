#include "bigrasp/gfo/grasp_quality.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_problem.h"

namespace bigrasp::gfo {
namespace {

constexpr double kPi = 3.14159265358979323846;
// qhull's facet offsets carry round-off of order 1e-15 of the O(1) wrench coordinates, times
// the few DISTround of its facet merging; 1e-9 is six orders above that and far below any
// difference the checks below are about.
constexpr double kHullTol = 1e-9;

Contact PointContact(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& nhat_W) {
  Contact c;
  c.hand = "h";
  c.finger = "f";
  c.p_WC = p_WC;
  c.nhat_W = nhat_W.normalized();
  c.J_WC = Eigen::Matrix3d::Identity() * 0.1;  // a fingertip 0.1 m from its joints
  c.tau_max = Eigen::Vector3d::Constant(0.5);
  return c;
}

// Contacts at R u_i on a sphere of radius R about p_WRef = 0, pushing along -u_i.
GraspProblem SphereGrasp(const std::vector<Eigen::Vector3d>& u, double mu, double R = 1.0) {
  GraspProblem p;
  p.mu = mu;
  p.w_e << 0, 0, -1, 0, 0, 0;
  for (const Eigen::Vector3d& ui : u) p.contacts.push_back(PointContact(R * ui, -ui));
  return p;
}

std::vector<Eigen::Vector3d> Equator3() {
  std::vector<Eigen::Vector3d> u;
  for (int i = 0; i < 3; ++i)
    u.emplace_back(std::cos(2 * kPi * i / 3), std::sin(2 * kPi * i / 3), 0.0);
  return u;
}

std::vector<Eigen::Vector3d> Tetrahedron4() {
  const double s = 1.0 / std::sqrt(3.0);
  return {{s, s, s}, {s, -s, -s}, {-s, s, -s}, {-s, -s, s}};
}

// Two fingers at +-r x pushing towards each other; with gamma > 0 both are soft fingers.
GraspProblem Pinch(double mu, double r, double gamma) {
  GraspProblem p = SphereGrasp({Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX()}, mu, r);
  if (gamma > 0)
    for (Contact& c : p.contacts) c.soft = SoftFinger{gamma, Eigen::Matrix3d::Identity()};
  return p;
}

// The L1 metrics only: the Minkowski sums are checked where a test is about them.
QualityOptions Edges(int k = 8) {
  QualityOptions o;
  o.friction_edges = k;
  o.compute_linf = false;
  o.compute_torque_limited = false;
  return o;
}

QualityOptions AllMetrics(int k) {
  QualityOptions o;
  o.friction_edges = k;
  return o;
}

TEST(GraspQualityTest, HardPinchIsNotForceClosureAndDoesNotCrash) {
  // Two hard contacts on one line cannot resist a torque about that line: every primitive
  // wrench has zero x moment, the set is rank 5, and qhull is never asked for a flat hull.
  for (int k : {4, 8}) {
    const GraspQuality q = ComputeGraspQuality(Pinch(0.5, 0.05, 0.0), AllMetrics(k));
    EXPECT_EQ(q.status, QualityStatus::kOk) << q.message;
    EXPECT_FALSE(q.force_closure);
    EXPECT_EQ(q.epsilon_l1, -1.0);
    EXPECT_EQ(q.epsilon_linf, -1.0);
    EXPECT_EQ(q.volume_l1, 0.0);
    EXPECT_FALSE(q.torque_limited_force_closure);
    EXPECT_EQ(q.epsilon_torque_limited, -1.0);
  }
  // The same pinch with soft-finger data, but the moment switched off.
  QualityOptions hard = Edges(8);
  hard.soft_finger_moment = false;
  const GraspQuality q = ComputeGraspQuality(Pinch(0.5, 0.05, 0.01), hard);
  EXPECT_FALSE(q.force_closure);
  EXPECT_EQ(q.soft_contacts, 0);
}

TEST(GraspQualityTest, SoftPinchEpsilonL1ClosedForm) {
  // Soft pinch: contacts at +-r x, L = r (the contact radius), torsion radius gamma.
  // Wrench coordinates (f_x, m_x / L, g) with g in the 4-d (f_y, f_z, m_y / L, m_z / L):
  // an edge of contact +x is f = -x + mu tau (tau a unit tangent), moment r x cross f, so
  // g = mu (tau, x cross tau); for contact -x, g = mu (tau, -x cross tau). The two planes
  // {(tau, J tau)} and {(tau, -J tau)} (J a quarter turn) are orthogonal, and in each the
  // edges form a regular k-gon of circumradius m = mu sqrt(2). So the points are
  //   (-1, +-g', a) with a a vertex of k-gon A,  (+1, +-g', b) with b one of k-gon B,
  // g' = gamma / L. 1 / epsilon is the largest |u| in the polar {u : h(u) <= 1},
  //   h(u) = |beta| g' + max(-alpha + m h_A(c_A), alpha + m h_B(c_B)),
  // u = (alpha, beta, c_A, c_B). The polar of a k-gon of circumradius m has vertices at
  // 1 / (m cos(pi/k)), so with s = 1 - |beta| g' and |alpha| <= s,
  //   |u|^2 = beta^2 + alpha^2 + ((s + alpha)^2 + (s - alpha)^2) / (m cos(pi/k))^2,
  // largest at alpha^2 = s^2: beta^2 + s^2 (1 + 2 / (mu cos(pi/k))^2), convex in |beta|, so
  // largest at beta = 0 or beta = 1 / g':
  //   epsilon_l1 = min(gamma / L, mu c / sqrt(mu^2 c^2 + 2)),  c = cos(pi / k).
  const double r = 0.05;
  for (int k : {4, 8, 16}) {
    for (double mu : {0.3, 0.8}) {
      for (double gamma : {0.002, 0.05}) {
        const GraspQuality q = ComputeGraspQuality(Pinch(mu, r, gamma), Edges(k));
        const double c = std::cos(kPi / k);
        const double expected = std::min(gamma / r, mu * c / std::sqrt(mu * mu * c * c + 2));
        ASSERT_EQ(q.status, QualityStatus::kOk) << q.message;
        EXPECT_TRUE(q.force_closure);
        EXPECT_EQ(q.soft_contacts, 2);
        EXPECT_EQ(q.length_source, LengthSource::kContactRadius);
        EXPECT_DOUBLE_EQ(q.characteristic_length_m, r);
        EXPECT_NEAR(q.epsilon_l1, expected, kHullTol)
            << "k " << k << " mu " << mu << " gamma " << gamma;
      }
    }
  }
}

// The sphere grasps' closed forms are derived for the exact friction cone. Contact i at R u_i
// (|u_i| = 1) pushes along n_i = -u_i; with L = R (the contact radius) a wrench of its exact cone
// with unit normal force is w = [-u_i + mu e; mu u_i x e], e a tangent with |e| <= 1. Its
// support in the direction u = (u_f, u_m) is
//   h_i(u) = -u_f.u_i + mu |P_i u_f + u_m x u_i|,   P_i = I - u_i u_i^T
// (u_m.(u_i x e) = e.(u_m x u_i), and u_m x u_i is tangent), and epsilon_l1 is the smallest
// max_i h_i(u) over unit u. The direction u* = (-a u_0, b u_0), a^2 + b^2 = 1 (push the object
// against contact 0 and twist it about that contact's axis), gives h_0(u*) = a (contact 0 can
// only push back) and, for j != 0 with c = u_0.u_j, h_j(u*) = a c + mu sqrt(1 - c^2): P_j u_0
// lies in the plane of u_0 and u_j, u_0 x u_j is normal to it, both have length
// sqrt(1 - c^2), so |P_j u_f + u_m x u_j| = sqrt(1 - c^2) sqrt(a^2 + b^2). Balancing the two,
//   a = mu sqrt(1 - c^2) / (1 - c) = mu sqrt((1 + c) / (1 - c)).
// - Tetrahedron (c = -1/3): a = mu (2 sqrt(2) / 3) / (4 / 3) = mu / sqrt(2), for mu <= sqrt(2).
// - Equator (c = -1/2):     a = mu (sqrt(3) / 2) / (3 / 2) = mu / sqrt(3), for mu <= sqrt(3).
// So epsilon <= a exactly. That u* is the minimiser (no other direction does better) is what the
// hull says: at 64 edges qhull's epsilon is within [cos(pi/64), 1] a for the tetrahedron at
// mu = 0.1 ... 1.4 and for the equator at mu = 0.6 ... 1.7, but not for the equator below
// mu ~ 0.55, where another direction wins (EquatorTiltBeatsTheClosedFormAtSmallMu).
// The inscribed k-gon of mu lies inside the exact cone of mu and contains the exact cone of
// mu cos(pi/k), and epsilon grows with the cone, so with a linear in mu:
//   cos(pi/k) a <= epsilon_l1(k edges) <= a,
// the tolerance of the checks (1.9 % at k = 16, 0.86 % at k = 24), plus kHullTol.
void ExpectSphereClosedForm(const std::vector<Eigen::Vector3d>& u, double mu, double a) {
  for (int k : {16, 24}) {
    const GraspQuality q = ComputeGraspQuality(SphereGrasp(u, mu), Edges(k));
    ASSERT_EQ(q.status, QualityStatus::kOk) << q.message;
    EXPECT_TRUE(q.force_closure);
    EXPECT_LE(q.epsilon_l1, a + kHullTol) << "mu " << mu << " k " << k;
    EXPECT_GE(q.epsilon_l1, std::cos(kPi / k) * a - kHullTol) << "mu " << mu << " k " << k;
  }
}

TEST(GraspQualityTest, TetrahedronEpsilonL1ClosedForm) {
  for (double mu : {0.2, 0.5, 1.0, 1.4})
    ExpectSphereClosedForm(Tetrahedron4(), mu, mu / std::sqrt(2.0));
}

TEST(GraspQualityTest, EquatorEpsilonL1ClosedForm) {
  for (double mu : {0.6, 0.8, 1.0, 1.5})
    ExpectSphereClosedForm(Equator3(), mu, mu / std::sqrt(3.0));
}

TEST(GraspQualityTest, EquatorTiltBeatsTheClosedFormAtSmallMu) {
  // At small mu the equator grasp is weakest against a tilt out of its plane: the direction
  // u' = (u_f, u_m) = ((p, 0, r / 2), (0, -r, 0)), p^2 + 5 r^2 / 4 = 1 (u_0 = x). For contact 0,
  // P_0 u_f + u_m x u_0 = (0, 0, r / 2) + (0, 0, r), so h_0 = -p + 3 mu r / 2; for contacts
  // 1, 2 (u_0.u_j = -1/2) the vertical parts r / 2 and -r / 2 cancel and the horizontal one
  // has length p sqrt(3) / 2, so h_j = p / 2 + mu p sqrt(3) / 2. Equal at
  // p = 3 mu r / (3 + mu sqrt(3)): at mu = 0.3 that is h(u') = 0.16940 < mu / sqrt(3) = 0.17321,
  // an exact upper bound on the exact cone's epsilon, so also on every inscribed k-gon's.
  const double mu = 0.3;
  const double p_per_r = 3 * mu / (3 + mu * std::sqrt(3.0));
  const double r = 1.0 / std::sqrt(p_per_r * p_per_r + 1.25);
  const double tilt_bound = p_per_r * r * (1 + mu * std::sqrt(3.0)) / 2;
  ASSERT_LT(tilt_bound, 0.98 * mu / std::sqrt(3.0));
  for (int k : {16, 24}) {
    const GraspQuality q = ComputeGraspQuality(SphereGrasp(Equator3(), mu), Edges(k));
    EXPECT_LE(q.epsilon_l1, tilt_bound + kHullTol) << "k " << k;
  }
}

// The branch and bound's bracket holds the exact value from qhull's hull of the sum.
void ExpectBracketHoldsExact(const GraspProblem& problem, int k) {
  QualityOptions exact = AllMetrics(k);
  exact.exact_sums = true;
  const GraspQuality e = ComputeGraspQuality(problem, exact);
  const GraspQuality b = ComputeGraspQuality(problem, AllMetrics(k));
  ASSERT_EQ(e.status, QualityStatus::kOk) << e.message;
  ASSERT_EQ(b.status, QualityStatus::kOk) << b.message;
  ASSERT_TRUE(e.force_closure);
  EXPECT_DOUBLE_EQ(e.epsilon_linf_lower, e.epsilon_linf);
  EXPECT_LE(b.epsilon_linf_lower, e.epsilon_linf + kHullTol);
  EXPECT_GE(b.epsilon_linf, e.epsilon_linf - kHullTol);
  EXPECT_LE(b.epsilon_torque_limited_lower, e.epsilon_torque_limited + kHullTol);
  EXPECT_GE(b.epsilon_torque_limited, e.epsilon_torque_limited - kHullTol);
  // W_Linf contains W_L1 (one contact at a time), so its epsilon is at least as large.
  EXPECT_GE(e.epsilon_linf, e.epsilon_l1 - kHullTol);
  EXPECT_GE(b.epsilon_linf_lower, b.epsilon_l1 - kHullTol);
}

TEST(GraspQualityTest, MinkowskiSumBracketHoldsTheExactHull) {
  ExpectBracketHoldsExact(Pinch(0.5, 0.05, 0.01), 8);
  ExpectBracketHoldsExact(SphereGrasp(Equator3(), 0.5), 4);
  ExpectBracketHoldsExact(SphereGrasp(Tetrahedron4(), 0.5), 4);
}

TEST(GraspQualityTest, SymmetricSphereGraspsAreForceClosure) {
  // Three contacts on the equator and four at a tetrahedron's vertices hold a sphere with
  // friction (mu > 0) and not without it (no contact force makes a moment about the centre).
  for (const auto& u : {Equator3(), Tetrahedron4()}) {
    const GraspQuality q = ComputeGraspQuality(SphereGrasp(u, 0.5), AllMetrics(8));
    EXPECT_TRUE(q.force_closure);
    EXPECT_GT(q.epsilon_l1, 0.0);
    EXPECT_GT(q.volume_l1, 0.0);
    EXPECT_TRUE(q.torque_limited_force_closure);
    const GraspQuality frictionless = ComputeGraspQuality(SphereGrasp(u, 0.0), AllMetrics(8));
    EXPECT_FALSE(frictionless.force_closure);
    EXPECT_EQ(frictionless.epsilon_l1, -1.0);
  }
}

TEST(GraspQualityTest, EquatorGraspIsInvariantUnderATurnAboutZ) {
  // For horizontal normals the tangent basis (t1 = unit(z x n), t2 = n x t1) turns with the
  // contacts, so a turn R about z maps every primitive wrench by diag(R, R): an isometry of
  // the wrench space. epsilon and volume are unchanged.
  std::vector<Eigen::Vector3d> turned;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const Eigen::Vector3d& u : Equator3()) turned.push_back(R * u);
  const GraspQuality a = ComputeGraspQuality(SphereGrasp(Equator3(), 0.5), Edges());
  const GraspQuality b = ComputeGraspQuality(SphereGrasp(turned, 0.5), Edges());
  EXPECT_NEAR(a.epsilon_l1, b.epsilon_l1, kHullTol);
  EXPECT_NEAR(a.volume_l1, b.volume_l1, kHullTol * a.volume_l1);
}

TEST(GraspQualityTest, ReferencePointInvariance) {
  // Moving the reference point by d maps every wrench by A = [I 0; -[d]x / L I]: linear,
  // invertible, det 1. So with L fixed the L1 volume and force closure are invariant, while
  // epsilon is not (A is not an isometry).
  QualityOptions fixed_length = AllMetrics(4);
  fixed_length.characteristic_length_m = 1.0;
  for (const auto& u : {Equator3(), Tetrahedron4()}) {
    GraspProblem p = SphereGrasp(u, 0.5);
    const GraspQuality a = ComputeGraspQuality(p, fixed_length);
    p.p_WRef = Eigen::Vector3d(0.3, -0.2, 0.1);
    const GraspQuality b = ComputeGraspQuality(p, fixed_length);
    EXPECT_EQ(a.force_closure, b.force_closure);
    EXPECT_EQ(a.torque_limited_force_closure, b.torque_limited_force_closure);
    EXPECT_NEAR(a.volume_l1, b.volume_l1, kHullTol * a.volume_l1);
  }
  // Not force closure stays so: the hard pinch about a moved reference point.
  GraspProblem pinch = Pinch(0.5, 0.05, 0.0);
  pinch.p_WRef = Eigen::Vector3d(0.01, 0.02, -0.03);
  EXPECT_FALSE(ComputeGraspQuality(pinch, fixed_length).force_closure);
}

TEST(GraspQualityTest, ScaleInvarianceWithTheDefaultLength) {
  // Scaling the grasp by s scales every moment and the default L (contact radius) by s: the
  // scaled wrenches are unchanged, so is every L1 metric.
  const GraspQuality a = ComputeGraspQuality(SphereGrasp(Tetrahedron4(), 0.5, 1.0), Edges());
  const GraspQuality b = ComputeGraspQuality(SphereGrasp(Tetrahedron4(), 0.5, 0.03), Edges());
  EXPECT_NEAR(a.epsilon_l1, b.epsilon_l1, kHullTol);
  EXPECT_NEAR(a.volume_l1, b.volume_l1, kHullTol * a.volume_l1);
  EXPECT_DOUBLE_EQ(b.characteristic_length_m, 0.03);
}

TEST(GraspQualityTest, EpsilonGrowsWithMu) {
  // With the same edge directions, the k-gon of mu1 < mu2 lies inside that of mu2.
  for (const auto& u : {Equator3(), Tetrahedron4()}) {
    double previous = -1.0;
    for (double mu : {0.1, 0.2, 0.4, 0.8}) {
      const double eps = ComputeGraspQuality(SphereGrasp(u, mu), Edges()).epsilon_l1;
      EXPECT_GT(eps, previous + kHullTol) << "mu " << mu;
      previous = eps;
    }
  }
}

TEST(GraspQualityTest, EpsilonGrowsWithEdgesTowardsTheExactCone) {
  // Doubling k keeps the old vertices, so epsilon does not decrease. And the inscribed k-gon
  // of mu contains the exact cone of mu cos(pi/k), which contains the K-gon of mu cos(pi/k),
  // while it lies in the exact cone of mu, inside the K-gon of mu / cos(pi/K). So for any K:
  //   eps(mu cos(pi/k), K) <= eps(mu, k) <= eps(mu / cos(pi/K), K),
  // a bracket on the exact cone's epsilon that closes as k grows.
  constexpr int K = 24;
  const double mu = 0.5;
  for (const auto& u : {Equator3(), Tetrahedron4()}) {
    double previous = -1.0;
    const double above =
        ComputeGraspQuality(SphereGrasp(u, mu / std::cos(kPi / K)), Edges(K)).epsilon_l1;
    for (int k : {4, 8, 16}) {
      const double eps = ComputeGraspQuality(SphereGrasp(u, mu), Edges(k)).epsilon_l1;
      const double below =
          ComputeGraspQuality(SphereGrasp(u, mu * std::cos(kPi / k)), Edges(K)).epsilon_l1;
      EXPECT_GE(eps, previous - kHullTol) << "k " << k;
      EXPECT_GE(eps, below - kHullTol) << "k " << k;
      EXPECT_LE(eps, above + kHullTol) << "k " << k;
      previous = eps;
    }
    // At k = 16 the bracket is within 5 % (cos(pi/16) = 0.981 and cos(pi/24) = 0.991 on mu).
    EXPECT_LT(above - previous, 0.05 * above);
  }
}

TEST(GraspQualityTest, TorqueLimitedEpsilonScalesWithTheTorqueLimits) {
  // W_tau is linear in tau_max: doubling every limit doubles the set and its epsilon. The
  // exact hull makes this a check of the halfspace intersection, not of the bracket.
  QualityOptions exact = AllMetrics(4);
  exact.exact_sums = true;
  exact.compute_linf = false;
  GraspProblem p = SphereGrasp(Equator3(), 0.5);
  const GraspQuality a = ComputeGraspQuality(p, exact);
  for (Contact& c : p.contacts) c.tau_max *= 2.0;
  const GraspQuality b = ComputeGraspQuality(p, exact);
  ASSERT_GT(a.epsilon_torque_limited, 0.0);
  EXPECT_NEAR(b.epsilon_torque_limited, 2.0 * a.epsilon_torque_limited,
              kHullTol * b.epsilon_torque_limited);
}

TEST(GraspQualityTest, LengthSourceIsReported) {
  GraspProblem p = SphereGrasp(Equator3(), 0.5, 0.04);
  QualityOptions o = Edges();
  EXPECT_EQ(ComputeGraspQuality(p, o).length_source, LengthSource::kContactRadius);
  o.object_radius_m = 0.06;
  GraspQuality q = ComputeGraspQuality(p, o);
  EXPECT_EQ(q.length_source, LengthSource::kObjectRadius);
  EXPECT_DOUBLE_EQ(q.characteristic_length_m, 0.06);
  o.characteristic_length_m = 0.1;
  q = ComputeGraspQuality(p, o);
  EXPECT_EQ(q.length_source, LengthSource::kOption);
  EXPECT_DOUBLE_EQ(q.characteristic_length_m, 0.1);
}

std::string ErrorOf(const GraspProblem& p, const QualityOptions& o) {
  try {
    ComputeGraspQuality(p, o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(GraspQualityTest, BadInputIsRejectedWithOneLine) {
  const GraspProblem good = SphereGrasp(Equator3(), 0.5);
  GraspProblem none = good;
  none.contacts.clear();
  EXPECT_EQ(ErrorOf(none, {}), "contacts: no contacts");
  GraspProblem negative_mu = good;
  negative_mu.mu = -0.1;
  EXPECT_EQ(ErrorOf(negative_mu, {}).rfind("mu: ", 0), 0u);
  for (double bad : {0.0, -1.0, std::nan("")}) {
    QualityOptions o;
    o.characteristic_length_m = bad;
    EXPECT_EQ(ErrorOf(good, o), "QualityOptions.characteristic_length_m: must be finite and > 0");
    QualityOptions r;
    r.object_radius_m = bad;
    EXPECT_EQ(ErrorOf(good, r), "QualityOptions.object_radius_m: must be finite and > 0");
  }
  EXPECT_EQ(ErrorOf(good, Edges(2)), "QualityOptions.friction_edges: must be >= 3, got 2");
  GraspProblem at_reference = good;
  for (Contact& c : at_reference.contacts) c.p_WC.setZero();
  EXPECT_EQ(ErrorOf(at_reference, {}).rfind("characteristic_length: ", 0), 0u);
  for (const std::string& e :
       {ErrorOf(none, {}), ErrorOf(negative_mu, {}), ErrorOf(good, Edges(2))}) {
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace bigrasp::gfo
