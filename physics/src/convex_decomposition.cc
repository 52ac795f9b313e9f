#include "bigrasp/physics/convex_decomposition.h"

#include <HACD/hacdHACD.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <numeric>
#include <stdexcept>

#include "bigrasp/physics/internal/decomposition_cache.h"
#include "bigrasp/physics/internal/vertex_clustering.h"

namespace bigrasp::physics {
namespace {

// FNV-1a over raw bytes.
void Hash(std::uint64_t* h, const void* data, std::size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    *h ^= bytes[i];
    *h *= 1099511628211ull;
  }
}

std::uint64_t ContentHash(const TriangleMesh& mesh, const ConvexDecompositionOptions& options) {
  std::uint64_t h = 14695981039346656037ull;
  for (const Eigen::Vector3d& v : mesh.vertices) Hash(&h, v.data(), 3 * sizeof(double));
  for (const Eigen::Vector3i& t : mesh.triangles) Hash(&h, t.data(), 3 * sizeof(int));
  // The version of the algorithm and of the entry format: a change makes old entries unused.
  const int version = 2;
  Hash(&h, &version, sizeof(int));
  Hash(&h, &options.concavity_fraction, sizeof(double));
  Hash(&h, &options.max_concavity_m, sizeof(double));
  Hash(&h, &options.convex_volume_tolerance, sizeof(double));
  Hash(&h, &options.max_pieces_per_component, sizeof(int));
  Hash(&h, &options.max_hacd_triangles, sizeof(int));
  return h;
}

// HACD's model scale: it normalises the mesh to this size, and its concavity is in these units.
constexpr double kHacdScale = 1000.0;

// HACD's progress callback has no user data: the state of this thread's decomposition.
struct Progress {
  bool enabled = false;
  std::chrono::steady_clock::time_point start, last;
  int num_triangles = 0;
};
thread_local Progress progress;

bool ReportProgress(const char* /*message*/, double percent, double /*concavity*/,
                    size_t /*vertices*/) {
  if (!progress.enabled) return true;
  const auto now = std::chrono::steady_clock::now();
  if (now - progress.start < std::chrono::seconds(1) ||
      now - progress.last < std::chrono::seconds(1)) {
    return true;
  }
  progress.last = now;
  std::fprintf(stderr, "bigrasp: convex decomposition of %d triangles: %.0f%%\n",
               progress.num_triangles, percent);
  return true;
}

// HACD's partition of `mesh`'s triangles into clusters, and their number.
std::vector<long> HacdPartition(const TriangleMesh& mesh, double concavity_fraction,
                                std::size_t* clusters) {
  std::vector<HACD::Vec3<HACD::Real>> points;
  points.reserve(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());
  std::vector<HACD::Vec3<long>> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  HACD::HACD hacd;
  hacd.SetPoints(points.data());
  hacd.SetNPoints(points.size());
  hacd.SetTriangles(triangles.data());
  hacd.SetNTriangles(triangles.size());
  hacd.SetScaleFactor(kHacdScale);
  hacd.SetConcavity(concavity_fraction * kHacdScale);
  hacd.SetNClusters(1);
  hacd.SetCompacityWeight(0.1);
  hacd.SetVolumeWeight(0.0);
  hacd.SetNVerticesPerCH(1000);
  hacd.SetAddExtraDistPoints(true);
  hacd.SetAddNeighboursDistPoints(true);
  hacd.SetAddFacesPoints(true);
  hacd.SetCallBack(&ReportProgress);
  if (!hacd.Compute(/*fullCH=*/true)) throw MeshError("mesh", "convex decomposition failed");
  const long* partition = hacd.GetPartition();
  *clusters = hacd.GetNClusters();
  if (partition == nullptr || *clusters == 0) {
    throw MeshError("mesh", "convex decomposition gave no pieces");
  }
  return std::vector<long>(partition, partition + mesh.triangles.size());
}

// HACD's partition of `component` computed on its simplification to at most `max_triangles`:
// each original triangle belongs to the cluster of a simplified triangle at one of its corners'
// cells.
std::vector<long> SimplifiedPartition(const TriangleMesh& component, int max_triangles,
                                      double concavity_fraction, std::size_t* clusters) {
  const internal::ClusteredMesh simple = internal::SimplifyToTriangles(component, max_triangles);
  const std::vector<long> simple_partition =
      HacdPartition(simple.mesh, concavity_fraction, clusters);
  std::vector<long> cluster_of_cell(simple.mesh.vertices.size(), -1);
  for (std::size_t t = 0; t < simple.mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) cluster_of_cell[simple.mesh.triangles[t][k]] = simple_partition[t];
  }
  std::vector<long> partition(component.triangles.size(), -1);
  for (std::size_t t = 0; t < component.triangles.size(); ++t) {
    for (int k = 0; k < 3 && partition[t] < 0; ++k) {
      partition[t] = cluster_of_cell[simple.cell_of_vertex[component.triangles[t][k]]];
    }
    if (partition[t] < 0) partition[t] = simple_partition.front();
  }
  return partition;
}

std::vector<TriangleMesh> DecomposeComponent(const TriangleMesh& component,
                                             const ConvexDecompositionOptions& options) {
  const TriangleMesh hull = ConvexHull(component);
  const double volume = ComputeMassProperties(component).volume_m3;
  if (ComputeMassProperties(hull).volume_m3 <= volume * (1.0 + options.convex_volume_tolerance)) {
    return {hull};
  }
  Eigen::Vector3d lo = component.vertices.front(), hi = lo;
  for (const Eigen::Vector3d& v : component.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double diagonal_m = (hi - lo).norm();
  const double fraction = options.max_concavity_m > 0.0
                              ? std::min(0.5, options.max_concavity_m / diagonal_m)
                              : options.concavity_fraction;
  std::size_t clusters = 0;
  const std::vector<long> partition =
      component.num_triangles() > options.max_hacd_triangles
          ? SimplifiedPartition(component, options.max_hacd_triangles, fraction, &clusters)
          : HacdPartition(component, fraction, &clusters);
  if (static_cast<int>(clusters) > options.max_pieces_per_component) {
    throw MeshError("mesh", "convex decomposition needs " + std::to_string(clusters) +
                                " pieces, more than " + options.max_pieces_name + " (" +
                                std::to_string(options.max_pieces_per_component) +
                                "): raise it, or allow a larger concavity");
  }
  // A flat cluster (one triangle, or a planar patch such as a fan of the floor) has no volume:
  // it is thickened inward, against its triangles' outward normals, by the concavity bound.
  const double thickness = fraction * diagonal_m;
  std::map<long, TriangleMesh> by_cluster;
  std::map<long, TriangleMesh> thickened;
  for (std::size_t t = 0; t < component.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = component.triangles[t];
    const Eigen::Vector3d& a = component.vertices[tri[0]];
    const Eigen::Vector3d& b = component.vertices[tri[1]];
    const Eigen::Vector3d& c = component.vertices[tri[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    // ConvexHull reads the vertices that triangles use: each cluster keeps its triangles.
    TriangleMesh& cluster = by_cluster[partition[t]];
    TriangleMesh& thick = thickened[partition[t]];
    const int k = cluster.num_vertices(), m = thick.num_vertices();
    cluster.vertices.insert(cluster.vertices.end(), {a, b, c});
    cluster.triangles.emplace_back(k, k + 1, k + 2);
    thick.vertices.insert(thick.vertices.end(),
                          {a, b, c, a - thickness * n, b - thickness * n, c - thickness * n});
    thick.triangles.emplace_back(m, m + 1, m + 2);
    thick.triangles.emplace_back(m + 3, m + 5, m + 4);
  }
  std::vector<TriangleMesh> pieces;
  for (auto& [id, cluster] : by_cluster) {
    try {
      pieces.push_back(ConvexHull(cluster));
    } catch (const MeshError&) {
      pieces.push_back(ConvexHull(thickened[id]));
    }
  }
  return pieces;
}

}  // namespace

bool ConvexDecompositionOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(std::isfinite(concavity_fraction) && concavity_fraction > 0.0 &&
        concavity_fraction < 1.0)) {
    return fail("concavity_fraction must be in (0, 1)");
  }
  if (!(std::isfinite(convex_volume_tolerance) && convex_volume_tolerance >= 0.0)) {
    return fail("convex_volume_tolerance must be >= 0");
  }
  if (!(std::isfinite(max_concavity_m) && max_concavity_m >= 0.0)) {
    return fail("max_concavity_m must be finite and >= 0 m (0: unset)");
  }
  if (max_pieces_per_component < 1) return fail("max_pieces_per_component must be >= 1");
  if (max_hacd_triangles < 4) return fail("max_hacd_triangles must be >= 4");
  return true;
}

std::vector<TriangleMesh> ConnectedComponents(const TriangleMesh& mesh) {
  std::vector<int> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&parent](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Eigen::Vector3i& t : mesh.triangles) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::map<int, std::size_t> component_of_root;
  std::vector<TriangleMesh> components;
  std::vector<std::map<int, int>> index_in(0);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const int root = find(t[0]);
    auto [it, added] = component_of_root.emplace(root, components.size());
    if (added) {
      components.emplace_back();
      index_in.emplace_back();
    }
    TriangleMesh& c = components[it->second];
    std::map<int, int>& index = index_in[it->second];
    Eigen::Vector3i local;
    for (int k = 0; k < 3; ++k) {
      auto [v, fresh] = index.emplace(t[k], static_cast<int>(c.vertices.size()));
      if (fresh) c.vertices.push_back(mesh.vertices[t[k]]);
      local[k] = v->second;
    }
    c.triangles.push_back(local);
  }
  return components;
}

ConvexDecomposition DecomposeConvex(const TriangleMesh& mesh,
                                    const ConvexDecompositionOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ConvexDecompositionOptions: " + why);
  if (mesh.triangles.empty()) throw MeshError("mesh", "no triangles to decompose");
  static std::mutex mutex;
  static std::map<std::uint64_t, std::vector<TriangleMesh>> cache;
  ConvexDecomposition out;
  out.content_hash = ContentHash(mesh, options);
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (internal::forget_decompositions_in_memory) cache.clear();
    internal::forget_decompositions_in_memory = false;
    const auto it = cache.find(out.content_hash);
    if (it != cache.end()) {
      out.pieces = it->second;
      out.from_cache = true;
      out.source = DecompositionSource::kMemoryCache;
      return out;
    }
  }
  const std::string dir = options.use_disk_cache ? internal::DecompositionCacheDir() : "";
  std::optional<std::vector<TriangleMesh>> stored;
  if (!dir.empty()) stored = internal::ReadCachedDecomposition(dir, out.content_hash);
  if (stored) {
    out.pieces = std::move(*stored);
    out.from_cache = true;
    out.source = DecompositionSource::kDiskCache;
  } else {
    progress.enabled = options.report_progress;
    progress.start = progress.last = std::chrono::steady_clock::now();
    progress.num_triangles = mesh.num_triangles();
    for (const TriangleMesh& component : ConnectedComponents(mesh)) {
      for (TriangleMesh& piece : DecomposeComponent(component, options)) {
        out.pieces.push_back(std::move(piece));
      }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - progress.start).count();
    if (options.report_progress && seconds >= 1.0) {
      std::fprintf(stderr, "bigrasp: convex decomposition of %d triangles: %zu pieces in %.1f s\n",
                   mesh.num_triangles(), out.pieces.size(), seconds);
    }
    std::string why;
    if (!dir.empty() &&
        !internal::WriteCachedDecomposition(dir, out.content_hash, out.pieces, &why)) {
      std::fprintf(stderr, "bigrasp: warning: convex decomposition cache not written: %s\n",
                   why.c_str());
    }
  }
  std::lock_guard<std::mutex> lock(mutex);
  cache.emplace(out.content_hash, out.pieces);
  return out;
}

namespace internal {
bool forget_decompositions_in_memory = false;
}  // namespace internal

}  // namespace bigrasp::physics
