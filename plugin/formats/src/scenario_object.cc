// The `object` section of a scenario file.

#include <optional>
#include <string>

#include "bigrasp/physics/object_urdf.h"
#include "bigrasp/physics/urdf_loader.h"
#include "scenario_reader.h"

namespace bigrasp::plugin::internal {
namespace {

Eigen::Matrix3d ReadInertia(const Reader& r, const YAML::Node& node, const std::string& field) {
  r.CheckMap(node, field, {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"});
  auto entry = [&](const char* key, bool required) {
    const YAML::Node value = required ? r.Required(node, field, key) : node[key];
    return value.IsDefined() ? r.Number(value, Reader::Join(field, key)) : 0.0;
  };
  Eigen::Matrix3d I;
  I(0, 0) = entry("ixx", true);
  I(1, 1) = entry("iyy", true);
  I(2, 2) = entry("izz", true);
  I(0, 1) = I(1, 0) = entry("ixy", false);
  I(0, 2) = I(2, 0) = entry("ixz", false);
  I(1, 2) = I(2, 1) = entry("iyz", false);
  const std::string why = physics::CheckInertia(I);
  if (!why.empty()) r.Fail(node, field, why + " (kg m^2 about the centre of mass)");
  return I;
}

// The keys that only a mesh object has.
void RefuseMeshKeys(const Reader& r, const YAML::Node& node, const std::string& field) {
  for (const char* key : {"mesh_file", "urdf", "package_paths", "collision_mesh_file",
                          "center_of_mass", "inertia", "bullet_shape", "decomposition"}) {
    if (node[key]) r.Fail(node[key], Reader::Join(field, key), "only for shape: mesh");
  }
}

// object.urdf and its package_paths; returns what the URDF says (read here so that its mass
// can stand in for the scenario's, and its errors name the key).
physics::ObjectUrdf ReadObjectUrdf(const Reader& r, const YAML::Node& node,
                                   const std::string& field, physics::ObjectSpec* object) {
  for (const char* key : {"mesh_file", "collision_mesh_file"}) {
    if (node[key]) {
      r.Fail(node[key], Reader::Join(field, key),
             "not with urdf (its <visual> is the exact surface, its <collision> the Bullet shape)");
    }
  }
  const std::string f = Reader::Join(field, "urdf");
  object->urdf = r.ExistingPath(node["urdf"], f);
  if (node["package_paths"]) {
    const std::string pf = Reader::Join(field, "package_paths");
    for (const auto& [package, dir] : r.Entries(node["package_paths"], pf)) {
      object->package_paths[package] = r.Directory(dir, pf + "." + package);
    }
  }
  physics::ObjectUrdf urdf;
  try {
    urdf = physics::ParseObjectUrdf(object->urdf, object->package_paths);
  } catch (const physics::UrdfError& e) {
    r.Fail(node["urdf"], f, e.what());
  }
  if (node["bullet_shape"] && !urdf.collisions.empty()) {
    r.Fail(node["bullet_shape"], Reader::Join(field, "bullet_shape"),
           "not with a URDF that has <collision> elements (they are the Bullet shape)");
  }
  return urdf;
}

// object.decomposition: the limits of a computed convex decomposition.
void ReadDecomposition(const Reader& r, const YAML::Node& node, const std::string& field,
                       physics::ConvexDecompositionOptions* options) {
  r.CheckMap(node, field, {"max_pieces", "max_concavity_m", "simplify_to_triangles"});
  if (node["max_pieces"]) {
    options->max_pieces_per_component =
        r.Integer(node["max_pieces"], Reader::Join(field, "max_pieces"), 1, 100000);
  }
  if (node["max_concavity_m"]) {
    options->max_concavity_m =
        r.Bounded(node["max_concavity_m"], Reader::Join(field, "max_concavity_m"), false, 1.0, "m");
  }
  if (node["simplify_to_triangles"]) {
    options->max_hacd_triangles = r.Integer(
        node["simplify_to_triangles"], Reader::Join(field, "simplify_to_triangles"), 100, 1000000);
  }
}

void ReadMeshObject(const Reader& r, const YAML::Node& node, const std::string& field,
                    physics::ObjectSpec* object, std::optional<physics::ObjectUrdf>* urdf) {
  object->shape = physics::ObjectShape::kMesh;
  if (node["semi_axes"]) {
    r.Fail(node["semi_axes"], Reader::Join(field, "semi_axes"), "only for shape: ellipsoid");
  }
  if (node["urdf"]) {
    *urdf = ReadObjectUrdf(r, node, field, object);
  } else {
    if (node["package_paths"]) {
      r.Fail(node["package_paths"], Reader::Join(field, "package_paths"), "only with urdf");
    }
    object->mesh_file =
        r.ExistingPath(r.Required(node, field, "mesh_file"), Reader::Join(field, "mesh_file"));
    if (node["collision_mesh_file"]) {
      const std::string f = Reader::Join(field, "collision_mesh_file");
      if (node["bullet_shape"]) {
        r.Fail(node["bullet_shape"], Reader::Join(field, "bullet_shape"),
               "give bullet_shape or collision_mesh_file, not both");
      }
      object->collision_mesh_file = r.ExistingPath(node["collision_mesh_file"], f);
    }
  }
  if (node["bullet_shape"]) {
    const std::string kind = r.OneOf(node["bullet_shape"], Reader::Join(field, "bullet_shape"),
                                     {"convex_hull", "convex_decomposition"});
    object->mesh_collision = kind == "convex_hull"
                                 ? physics::ObjectModel::MeshCollision::kConvexHull
                                 : physics::ObjectModel::MeshCollision::kConvexDecomposition;
  }
  if (node["decomposition"]) {
    const std::string f = Reader::Join(field, "decomposition");
    if (object->mesh_collision != physics::ObjectModel::MeshCollision::kConvexDecomposition) {
      r.Fail(node["decomposition"], f, "only with bullet_shape: convex_decomposition");
    }
    ReadDecomposition(r, node["decomposition"], f, &object->decomposition);
  }
  if (node["center_of_mass"]) {
    object->center_of_mass_m =
        r.Numbers(node["center_of_mass"], Reader::Join(field, "center_of_mass"), 3);
  }
  if (node["inertia"]) {
    object->inertia_kg_m2 = ReadInertia(r, node["inertia"], Reader::Join(field, "inertia"));
  }
}

}  // namespace

physics::ObjectSpec ReadObject(const Reader& r, const YAML::Node& node, const std::string& field) {
  r.CheckMap(node, field,
             {"shape", "semi_axes", "mesh_file", "urdf", "package_paths", "collision_mesh_file",
              "center_of_mass", "inertia", "mass_kg", "weight_n", "pose", "bullet_shape",
              "decomposition"});
  physics::ObjectSpec object;
  // A URDF object is a mesh object: `shape` may be left out.
  const std::string shape = node["urdf"] && !node["shape"]
                                ? std::string("mesh")
                                : r.OneOf(r.Required(node, field, "shape"),
                                          Reader::Join(field, "shape"), {"ellipsoid", "mesh"});
  std::optional<physics::ObjectUrdf> urdf;
  if (shape == "ellipsoid") {
    object.shape = physics::ObjectShape::kEllipsoid;
    RefuseMeshKeys(r, node, field);
    const std::string f = Reader::Join(field, "semi_axes");
    const YAML::Node axes = r.Required(node, field, "semi_axes");
    object.semi_axes_m = r.Numbers(axes, f, 3);
    for (int i = 0; i < 3; ++i) {
      if (!(object.semi_axes_m[i] > 0)) r.Fail(axes[i], Reader::Index(f, i), "must be > 0 (m)");
    }
  } else {
    ReadMeshObject(r, node, field, &object, &urdf);
  }
  const bool has_mass = static_cast<bool>(node["mass_kg"]);
  const bool has_weight = static_cast<bool>(node["weight_n"]);
  if (has_mass && has_weight) {
    r.Fail(node, Reader::Join(field, "mass_kg"), "give exactly one of mass_kg and weight_n");
  }
  if (has_mass) {
    object.mass_kg = r.Positive(node["mass_kg"], Reader::Join(field, "mass_kg"));
  } else if (has_weight) {
    object.mass_kg =
        r.Positive(node["weight_n"], Reader::Join(field, "weight_n")) / physics::kStandardGravity;
  } else if (urdf && urdf->inertial) {
    object.mass_kg = urdf->inertial->mass_kg;
    object.mass_from_urdf = true;
  } else {
    r.Fail(
        node, Reader::Join(field, "mass_kg"),
        urdf ? "required: the URDF " + urdf->path + " has no <inertial> (give mass_kg or weight_n)"
             : std::string("give exactly one of mass_kg and weight_n"));
  }
  if (node["pose"]) object.X_WO = ReadPose(r, node["pose"], Reader::Join(field, "pose"));
  return object;
}

}  // namespace bigrasp::plugin::internal
