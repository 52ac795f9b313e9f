#pragma once

#include <cmath>

#include "bigrasp/physics/contact_query.h"
#include "bigrasp/physics/triangle_mesh.h"

namespace bigrasp::physics::testing {

/// Closed outward UV tessellation of the ellipsoid with semi-axes s: n_lat
/// latitude bands, n_lon longitudes, poles on +-z, every vertex ON the surface.
inline TriangleMesh TessellatedEllipsoid(const Eigen::Vector3d& s, int n_lat, int n_lon) {
  TriangleMesh m;
  m.vertices.emplace_back(0, 0, -s.z());
  for (int i = 1; i < n_lat; ++i) {
    const double el = -M_PI / 2 + M_PI * i / n_lat;
    for (int j = 0; j < n_lon; ++j)
      m.vertices.push_back(EllipsoidSurfacePoint(s, 2 * M_PI * j / n_lon, el));
  }
  m.vertices.emplace_back(0, 0, s.z());
  const int top = m.num_vertices() - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * n_lon + (j % n_lon); };
  for (int j = 0; j < n_lon; ++j) m.triangles.emplace_back(0, ring(1, j + 1), ring(1, j));
  for (int i = 1; i + 1 < n_lat; ++i) {
    for (int j = 0; j < n_lon; ++j) {
      m.triangles.emplace_back(ring(i, j), ring(i, j + 1), ring(i + 1, j + 1));
      m.triangles.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i + 1, j));
    }
  }
  for (int j = 0; j < n_lon; ++j)
    m.triangles.emplace_back(top, ring(n_lat - 1, j), ring(n_lat - 1, j + 1));
  return m;
}

/// Largest circumradius over the mesh's triangles (m).
inline double MaxCircumradius(const TriangleMesh& m) {
  double worst = 0.0;
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    const double area2 = (b - a).cross(c - a).norm();
    worst = std::max(worst, (b - a).norm() * (c - b).norm() * (a - c).norm() / (2.0 * area2));
  }
  return worst;
}

}  // namespace bigrasp::physics::testing
