#include "bigrasp/physics/mesh_creases.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/physics/internal/closest_on_triangle.h"

namespace bigrasp::physics {
namespace {

using bigrasp::internal::Fail;
using bigrasp::internal::kPi;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A point this close to a triangle lies on it: far above the rounding of a closest point
// (~1e-17 m on a 0.1 m object), far below any feature of a mesh.
constexpr double kOnSurfaceM = 1e-9;

double SegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double s = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

}  // namespace

bool CreaseClearance::IsValid(std::string* why) const {
  if (!(std::isfinite(clearance_m) && clearance_m >= 0.0)) {
    return Fail(why, "crease clearance_m: must be finite and >= 0");
  }
  if (!(min_angle_rad > 0.0 && min_angle_rad < kPi)) {
    return Fail(why, "crease min_angle_rad: must be in (0, pi)");
  }
  return true;
}

MeshCreases::MeshCreases(const TriangleMesh& mesh_O) : mesh_(mesh_O) {
  const int nt = mesh_.num_triangles();
  const int64_t nv = mesh_.num_vertices();
  face_normals_.resize(nt);
  triangle_edges_.resize(nt);
  std::unordered_map<int64_t, int> edge_of;  // key min * nv + max
  edge_of.reserve(static_cast<size_t>(nt) * 3 / 2 + 1);
  for (int t = 0; t < nt; ++t) {
    const Eigen::Vector3i& tri = mesh_.triangles[t];
    const Eigen::Vector3d n = (mesh_.vertices[tri[1]] - mesh_.vertices[tri[0]])
                                  .cross(mesh_.vertices[tri[2]] - mesh_.vertices[tri[0]]);
    face_normals_[t] = n.norm() > 0.0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const int u = tri[k], v = tri[(k + 1) % 3];
      const int64_t key = std::min<int64_t>(u, v) * nv + std::max<int64_t>(u, v);
      auto [it, inserted] = edge_of.try_emplace(key, static_cast<int>(edges_.size()));
      if (inserted) {
        Edge e;
        e.a = std::min(u, v);
        e.b = std::max(u, v);
        e.t0 = t;
        edges_.push_back(e);
      } else {
        Edge& e = edges_[it->second];
        // A third triangle on an edge: non-manifold; the edge joins nothing.
        e.t1 = e.t1 == -1 ? t : -2;
      }
      triangle_edges_[t][k] = it->second;
    }
  }
  for (Edge& e : edges_) {
    if (e.t1 < 0) {
      e.t1 = -1;
      continue;
    }
    const Eigen::Vector3d& n0 = face_normals_[e.t0];
    const Eigen::Vector3d& n1 = face_normals_[e.t1];
    e.angle_rad = std::acos(std::clamp(n0.dot(n1), -1.0, 1.0));
    // Convex when the far vertex of the second triangle lies below the first one's plane.
    const Eigen::Vector3i& tri1 = mesh_.triangles[e.t1];
    int far = tri1[0];
    for (int k = 0; k < 3; ++k)
      if (tri1[k] != e.a && tri1[k] != e.b) far = tri1[k];
    e.convex = n0.dot(mesh_.vertices[far] - mesh_.vertices[e.a]) < 0.0;
  }
}

bool MeshCreases::IsCrease(const Edge& e, double min_angle_rad) const {
  return e.t1 >= 0 && e.angle_rad > min_angle_rad;
}

bool MeshCreases::IsConvexCrease(const Edge& e, double min_angle_rad) const {
  return IsCrease(e, min_angle_rad) && e.convex;
}

double MeshCreases::TriangleDistance(const Eigen::Vector3d& p, int t,
                                     Eigen::Vector3d* closest) const {
  const Eigen::Vector3i& tri = mesh_.triangles[t];
  internal::TriangleFeature feature;
  *closest = internal::ClosestOnTriangle(p, mesh_.vertices[tri[0]], mesh_.vertices[tri[1]],
                                         mesh_.vertices[tri[2]], &feature);
  return (p - *closest).norm();
}

double MeshCreases::Clearance(const Eigen::Vector3d& p_O, double min_angle_rad) const {
  double clearance = kInfinity;
  for (const Edge& e : edges_) {
    if (!IsConvexCrease(e, min_angle_rad)) continue;
    clearance = std::min(clearance, SegmentDistance(p_O, mesh_.vertices[e.a], mesh_.vertices[e.b]));
  }
  return clearance;
}

int MeshCreases::NumConvexCreases(double min_angle_rad) const {
  return static_cast<int>(std::count_if(edges_.begin(), edges_.end(), [&](const Edge& e) {
    return IsConvexCrease(e, min_angle_rad);
  }));
}

CreasePlacement MeshCreases::Place(const Eigen::Vector3d& p_OS, const Eigen::Vector3d& hint_O,
                                   const CreaseClearance& rule) const {
  std::string why;
  if (!rule.IsValid(&why)) throw std::invalid_argument("MeshCreases::Place: " + why);
  if (!p_OS.allFinite() || !hint_O.allFinite()) {
    throw std::invalid_argument("MeshCreases::Place: non-finite point or hint");
  }
  const double delta = rule.clearance_m;
  const double reach = 3.0 * delta;  // how far the point may move, and the patch's extent

  // The triangles at p_OS (one inside a face, two on an edge, a fan at a vertex).
  std::vector<int> at;
  std::vector<double> distance(mesh_.triangles.size());
  Eigen::Vector3d closest;
  for (int t = 0; t < mesh_.num_triangles(); ++t) {
    distance[t] = TriangleDistance(p_OS, t, &closest);
    if (distance[t] <= kOnSurfaceM) at.push_back(t);
  }
  if (at.empty()) {
    throw std::invalid_argument("MeshCreases::Place: the point is not on the mesh surface");
  }

  // The convex creases that can limit a point within reach.
  std::vector<int> creases;
  for (int i = 0; i < static_cast<int>(edges_.size()); ++i) {
    const Edge& e = edges_[i];
    if (!IsConvexCrease(e, rule.min_angle_rad)) continue;
    if (SegmentDistance(p_OS, mesh_.vertices[e.a], mesh_.vertices[e.b]) <= reach + delta) {
      creases.push_back(i);
    }
  }
  auto clearance_of = [&](const Eigen::Vector3d& p) {
    double c = kInfinity;
    for (const int i : creases) {
      c = std::min(c, SegmentDistance(p, mesh_.vertices[edges_[i].a], mesh_.vertices[edges_[i].b]));
    }
    return c;
  };

  CreasePlacement placement;
  placement.p_OS = p_OS;
  placement.triangle = at.front();
  placement.clearance_m = clearance_of(p_OS);
  if (delta == 0.0 || placement.clearance_m >= delta) {
    placement.clearance_m = Clearance(p_OS, rule.min_angle_rad);
    return placement;
  }

  // The patch: from the triangle at p_OS that faces the hint, every triangle joined to it by
  // edges that are not creases, within reach of p_OS.
  int start = at.front();
  double best_facing = -kInfinity;
  for (const int t : at) {
    const double facing = face_normals_[t].dot(hint_O);
    if (facing > best_facing + 1e-12) {
      best_facing = facing;
      start = t;
    }
  }
  std::vector<char> in_patch(mesh_.triangles.size(), 0);
  std::vector<int> patch{start};
  in_patch[start] = 1;
  for (size_t next = 0; next < patch.size(); ++next) {
    for (const int i : triangle_edges_[patch[next]]) {
      const Edge& e = edges_[i];
      if (e.t1 < 0 || IsCrease(e, rule.min_angle_rad)) continue;
      for (const int t : {e.t0, e.t1}) {
        if (in_patch[t] || distance[t] > reach) continue;
        in_patch[t] = 1;
        patch.push_back(t);
      }
    }
  }

  // Candidates: a grid in the start triangle's plane, each projected onto the patch. The
  // nearest that keeps the clearance wins; failing that, the one farthest from the creases.
  const Eigen::Vector3d& n = face_normals_[start];
  const Eigen::Vector3d e1 = n.unitOrthogonal();
  const Eigen::Vector3d e2 = n.cross(e1);
  const double step = delta / 8.0;
  const int half = static_cast<int>(std::ceil(reach / step));
  bool found = false;
  double best_shift = kInfinity;
  double best_clearance = placement.clearance_m;
  for (int i = -half; i <= half; ++i) {
    for (int j = -half; j <= half; ++j) {
      const Eigen::Vector3d q = p_OS + step * (i * e1 + j * e2);
      if ((q - p_OS).norm() > reach) continue;
      Eigen::Vector3d c = q;
      int holder = -1;
      double d_best = kInfinity;
      for (const int t : patch) {
        const double d = TriangleDistance(q, t, &closest);
        if (d < d_best) {
          d_best = d;
          c = closest;
          holder = t;
        }
      }
      const double clearance = clearance_of(c);
      const double shift = (c - p_OS).norm();
      const bool keeps = clearance >= delta;
      // Clearances within kOnSurfaceM are the same: the rounding of the projection would
      // otherwise pick among equally clear points by it instead of by the shift.
      const bool clearer = clearance > best_clearance + kOnSurfaceM;
      const bool as_clear = !clearer && clearance >= best_clearance - kOnSurfaceM;
      const bool better = keeps ? (!found || shift < best_shift)
                                : (!found && (clearer || (as_clear && shift < best_shift)));
      if (!better) continue;
      found = found || keeps;
      best_shift = shift;
      best_clearance = clearance;
      placement.p_OS = c;
      placement.triangle = holder;
    }
  }
  placement.clearance_m = Clearance(placement.p_OS, rule.min_angle_rad);
  placement.shift_m = (placement.p_OS - p_OS).norm();
  return placement;
}

}  // namespace bigrasp::physics
