// The object of a scene from its ObjectSpec: the exact surface, the Bullet pieces and the mass
// properties, from a mesh file or a one-link URDF and the scenario's keys.

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/mesh_pieces.h"
#include "bigrasp/physics/object_urdf.h"
#include "bigrasp/physics/urdf_loader.h"

namespace bigrasp::physics {
namespace {

[[noreturn]] void Throw(const std::string& field, const std::string& message) {
  throw std::runtime_error("object." + field + ": " + message);
}

// What to do with a decomposition given where the exact surface belongs. `overlap`: its pieces
// overlap, so it is one; otherwise it may also be a surface that is merely not closed.
std::string Advice(bool from_urdf, bool overlap) {
  const std::string lead = overlap ? "a convex decomposition is no exact surface: give it as "
                                   : "if it is a convex decomposition, give it as ";
  return lead + (from_urdf ? "the URDF's <collision> and the object's one closed surface as its "
                             "<visual>"
                           : "object.collision_mesh_file (or a URDF <collision>) and the "
                             "object's one closed surface as mesh_file");
}

// The exact surface from `load` (a loader taking the mesh options), refused when it is a set of
// pieces: several pieces that are not one closed 2-manifold, or pieces that overlap.
TriangleMesh LoadExactSurface(const std::string& field, const std::string& file, bool from_urdf,
                              const std::function<TriangleMesh(const MeshLoadOptions&)>& load) {
  TriangleMesh mesh;
  try {
    mesh = load(MeshLoadOptions());
  } catch (const MeshError& closed_error) {
    MeshLoadOptions open;
    open.require_closed = false;
    int pieces = 0;
    try {
      // Pieces that share vertex positions weld into one component: count the groups too.
      pieces = std::max(NumConnectedComponents(load(open)), NumObjGroups(file));
    } catch (const MeshError&) {
      Throw(field, closed_error.what());
    }
    if (pieces > 1) {
      Throw(field, file + ": not one closed 2-manifold but " + std::to_string(pieces) +
                       " separate pieces (" +
                       std::string(closed_error.what()).substr(file.size() + 2) + "); " +
                       Advice(from_urdf, false));
    }
    Throw(field, closed_error.what());
  }
  const std::string overlap = FindOverlappingPieces(mesh);
  if (!overlap.empty()) Throw(field, file + ": " + overlap + "; " + Advice(from_urdf, true));
  return mesh;
}

ObjectModel MeshObjectFromUrdf(const ObjectSpec& spec, ObjectModel::MeshOptions options) {
  ObjectUrdf urdf;
  std::vector<TriangleMesh> pieces;
  try {
    urdf = ParseObjectUrdf(spec.urdf, spec.package_paths);
    pieces = LoadCollisionPieces(urdf);
  } catch (const UrdfError& e) {
    Throw("urdf", e.what());
  }
  TriangleMesh surface =
      LoadExactSurface("urdf", urdf.visual.mesh_file, true,
                       [&urdf](const MeshLoadOptions& o) { return LoadVisualSurface(urdf, o); });
  if (urdf.inertial) {
    if (!spec.center_of_mass_m) {
      options.p_OCom = urdf.inertial->p_OCom;
      options.com_source = PropertySource::kUrdf;
    }
    if (!spec.inertia_kg_m2) {
      // The same distribution at the mass used: the inertia scales with the mass.
      options.I_Com_O = urdf.inertial->I_Com_O * (spec.mass_kg / urdf.inertial->mass_kg);
      options.inertia_source = PropertySource::kUrdf;
    }
  }
  options.collision_pieces = std::move(pieces);
  if (!options.collision_pieces.empty()) options.collision_source = spec.urdf;
  options.lateral_friction = urdf.lateral_friction;
  try {
    return ObjectModel::FromMesh(std::move(surface), urdf.visual.mesh_file, options);
  } catch (const std::exception& e) {
    Throw("urdf", e.what());
  }
}

ObjectModel MeshObjectFromFile(const ObjectSpec& spec, ObjectModel::MeshOptions options) {
  if (!spec.collision_mesh_file.empty()) {
    try {
      options.collision_pieces = LoadConvexPieces(spec.collision_mesh_file);
    } catch (const MeshError& e) {
      Throw("collision_mesh_file", e.what());
    }
    options.collision_source = spec.collision_mesh_file;
  }
  TriangleMesh surface = LoadExactSurface(
      "mesh_file", spec.mesh_file, false,
      [&spec](const MeshLoadOptions& o) { return LoadTriangleMesh(spec.mesh_file, o); });
  try {
    return ObjectModel::FromMesh(std::move(surface), spec.mesh_file, options);
  } catch (const std::exception& e) {
    Throw("mesh_file", e.what());
  }
}

}  // namespace

ObjectModel MakeObjectModel(const ObjectSpec& spec) {
  if (spec.shape == ObjectShape::kEllipsoid) {
    try {
      return ObjectModel::Ellipsoid(spec.semi_axes_m, spec.mass_kg);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("object: ") + e.what());
    }
  }
  ObjectModel::MeshOptions options;
  options.mass_kg = spec.mass_kg;
  options.mass_source = spec.mass_from_urdf ? PropertySource::kUrdf : PropertySource::kScenario;
  options.collision = spec.mesh_collision;
  options.decomposition = spec.decomposition;
  options.decomposition.max_pieces_name = "object.decomposition.max_pieces";
  if (spec.center_of_mass_m) {
    options.p_OCom = spec.center_of_mass_m;
    options.com_source = PropertySource::kScenario;
  }
  if (spec.inertia_kg_m2) {
    options.I_Com_O = spec.inertia_kg_m2;
    options.inertia_source = PropertySource::kScenario;
  }
  return spec.urdf.empty() ? MeshObjectFromFile(spec, std::move(options))
                           : MeshObjectFromUrdf(spec, std::move(options));
}

}  // namespace bigrasp::physics
