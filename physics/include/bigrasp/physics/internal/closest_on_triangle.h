#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace bigrasp::physics::internal {

// Feature of a triangle that holds the closest point: a vertex (index k), an
// edge (k, k+1 mod 3), or the face interior.
struct TriangleFeature {
  enum Kind { kVertex, kEdge, kFace } kind = kFace;
  int k = 0;
};

// Closest point of triangle (a, b, c) to p by Voronoi regions of its features
// (as in Ericson, Real-Time Collision Detection, 5.1.5), with the feature. Inline: it is the
// inner loop of every mesh contact query.
inline Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                         TriangleFeature* feature) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    *feature = {TriangleFeature::kVertex, 0};
    return a;
  }
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) {
    *feature = {TriangleFeature::kVertex, 1};
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    *feature = {TriangleFeature::kEdge, 0};
    return a + d1 / (d1 - d3) * ab;
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) {
    *feature = {TriangleFeature::kVertex, 2};
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    *feature = {TriangleFeature::kEdge, 2};  // edge (c, a)
    return a + d2 / (d2 - d6) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    *feature = {TriangleFeature::kEdge, 1};  // edge (b, c)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  *feature = {TriangleFeature::kFace, 0};
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace bigrasp::physics::internal
