#include "bigrasp/physics/internal/vertex_clustering.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

namespace bigrasp::physics::internal {

ClusteredMesh ClusterVertices(const TriangleMesh& mesh, double cell_m) {
  if (!(std::isfinite(cell_m) && cell_m > 0.0)) {
    throw std::invalid_argument("ClusterVertices: cell_m must be finite and > 0");
  }
  ClusteredMesh out;
  if (mesh.vertices.empty()) return out;
  Eigen::Vector3d lo = mesh.vertices.front();
  for (const Eigen::Vector3d& v : mesh.vertices) lo = lo.cwiseMin(v);
  std::map<std::array<long, 3>, int> cell_index;
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  out.cell_of_vertex.reserve(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) {
    const Eigen::Vector3d g = ((v - lo) / cell_m).array().floor();
    const std::array<long, 3> key = {static_cast<long>(g.x()), static_cast<long>(g.y()),
                                     static_cast<long>(g.z())};
    const auto [it, added] = cell_index.emplace(key, static_cast<int>(sum.size()));
    if (added) {
      sum.push_back(Eigen::Vector3d::Zero());
      count.push_back(0);
    }
    sum[it->second] += v;
    ++count[it->second];
    out.cell_of_vertex.push_back(it->second);
  }
  out.mesh.vertices.resize(sum.size());
  for (size_t i = 0; i < sum.size(); ++i) out.mesh.vertices[i] = sum[i] / count[i];
  std::set<std::array<int, 3>> seen;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const int a = out.cell_of_vertex[t[0]], b = out.cell_of_vertex[t[1]],
              c = out.cell_of_vertex[t[2]];
    if (a == b || b == c || a == c) continue;
    std::array<int, 3> sorted = {a, b, c};
    std::sort(sorted.begin(), sorted.end());
    if (!seen.insert(sorted).second) continue;
    out.mesh.triangles.emplace_back(a, b, c);
  }
  return out;
}

ClusteredMesh SimplifyToTriangles(const TriangleMesh& mesh, int max_triangles) {
  if (max_triangles < 1) throw std::invalid_argument("SimplifyToTriangles: max_triangles < 1");
  Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  // The triangle count grows as the cell shrinks, roughly as its inverse square: bisect the
  // cell's logarithm between a coarse grid and one fine enough to keep every triangle.
  double coarse = (hi - lo).norm() / 8.0, fine = coarse;
  ClusteredMesh best = ClusterVertices(mesh, coarse);
  if (best.mesh.num_triangles() > max_triangles) return best;
  while (fine > 1e-9) {
    fine /= 2.0;
    ClusteredMesh next = ClusterVertices(mesh, fine);
    if (next.mesh.num_triangles() > max_triangles) break;
    best = std::move(next);
    coarse = fine;
    if (best.mesh.num_triangles() >= mesh.num_triangles()) return best;
  }
  for (int i = 0; i < 12 && best.mesh.num_triangles() < max_triangles / 2 + max_triangles / 4;
       ++i) {
    const double mid = std::sqrt(coarse * fine);
    ClusteredMesh next = ClusterVertices(mesh, mid);
    if (next.mesh.num_triangles() > max_triangles) {
      fine = mid;
    } else {
      best = std::move(next);
      coarse = mid;
    }
  }
  return best;
}

}  // namespace bigrasp::physics::internal
