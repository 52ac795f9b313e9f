// decomposition_time MESH [SIMPLIFY_TO_TRIANGLES]: the convex decomposition of one mesh file as
// bullet_shape: convex_decomposition computes it (DecomposeConvex with the scenario defaults and
// the on-disk cache of $BIGRASP_CACHE_DIR), with the process's CPU time and where the pieces came
// from. Peak memory: run it under /usr/bin/time -v. SIMPLIFY_TO_TRIANGLES 0 skips the
// simplification. docs/measurements.md gives the numbers.
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "bigrasp/physics/convex_decomposition.h"
#include "bigrasp/physics/object_model.h"

namespace {

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

const char* ToString(bigrasp::physics::DecompositionSource source) {
  switch (source) {
    case bigrasp::physics::DecompositionSource::kComputed:
      return "computed";
    case bigrasp::physics::DecompositionSource::kMemoryCache:
      return "memory cache";
    case bigrasp::physics::DecompositionSource::kDiskCache:
      return "disk cache";
  }
  return "unknown";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: decomposition_time MESH [SIMPLIFY_TO_TRIANGLES]\n");
    return 2;
  }
  try {
    const bigrasp::physics::TriangleMesh mesh = bigrasp::physics::LoadTriangleMesh(argv[1]);
    bigrasp::physics::ConvexDecompositionOptions options;
    if (argc == 3) {
      const int target = std::atoi(argv[2]);
      options.max_hacd_triangles = target > 0 ? target : mesh.num_triangles();
    }
    const double load_s = CpuSeconds();
    const bigrasp::physics::ConvexDecomposition d = DecomposeConvex(mesh, options);
    const double decompose_s = CpuSeconds() - load_s;
    // The object's Bullet shape from those pieces (the cache now holds them), as validate
    // builds it: the compound of the pieces shrunk by the margin.
    bigrasp::physics::ObjectModel::MeshOptions object;
    object.mass_kg = 1.0;
    object.collision = bigrasp::physics::ObjectModel::MeshCollision::kConvexDecomposition;
    object.decomposition = options;
    const double before_shape_s = CpuSeconds();
    const bigrasp::physics::ObjectModel model =
        bigrasp::physics::ObjectModel::FromMesh(mesh, argv[1], object);
    model.bullet_shape();
    std::printf(
        "%s: %d triangles, %zu pieces (%s), %.2f s CPU to decompose, %.2f s to load, %.2f s "
        "for the object and its Bullet shape\n",
        argv[1], mesh.num_triangles(), d.pieces.size(), ToString(d.source), decompose_s, load_s,
        CpuSeconds() - before_shape_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "decomposition_time: %s\n", e.what());
    return 2;
  }
  return 0;
}
