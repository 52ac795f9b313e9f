#include "bigrasp/plugin/object_info.h"

#include <cstdio>
#include <nlohmann/json.hpp>

namespace bigrasp::plugin {
namespace {

using nlohmann::ordered_json;

const char* ShapeKind(const physics::ObjectModel& object) {
  if (object.shape() == physics::ObjectModel::Shape::kEllipsoid) return "ellipsoid";
  if (!object.collision_source().empty()) return "pieces";
  return object.mesh_collision() == physics::ObjectModel::MeshCollision::kConvexDecomposition
             ? "convex_decomposition"
             : "convex_hull";
}

}  // namespace

std::string ObjectInfoJson(const physics::ObjectModel& object, double mu) {
  const Eigen::Vector3d& c = object.p_OCom();
  const Eigen::Matrix3d& I = object.I_Com_O();
  const Eigen::Vector3d& d = object.principal_moments();
  const std::optional<double>& lateral = object.lateral_friction();
  ordered_json out = {
      {"source", object.source()},
      {"mass_kg", object.mass_kg()},
      {"mass_source", physics::ToString(object.mass_source())},
      {"center_of_mass", {c.x(), c.y(), c.z()}},
      {"center_of_mass_source", physics::ToString(object.com_source())},
      {"inertia",
       {{"ixx", I(0, 0)},
        {"iyy", I(1, 1)},
        {"izz", I(2, 2)},
        {"ixy", I(0, 1)},
        {"ixz", I(0, 2)},
        {"iyz", I(1, 2)}}},
      {"inertia_source", physics::ToString(object.inertia_source())},
      {"principal_moments", {d.x(), d.y(), d.z()}},
      {"friction",
       {{"mu", mu},
        {"mu_source", "scenario"},
        {"lateral_friction", lateral ? ordered_json(*lateral) : ordered_json(nullptr)},
        {"lateral_friction_source", lateral ? ordered_json("urdf") : ordered_json(nullptr)}}},
      {"bullet_shape",
       {{"kind", ShapeKind(object)},
        {"pieces", static_cast<int>(object.pieces().size())},
        {"source", object.collision_source().empty() ? ordered_json(nullptr)
                                                     : ordered_json(object.collision_source())}}}};
  return out.dump(2);
}

std::string ObjectInfoSummary(const physics::ObjectModel& object, double mu) {
  const Eigen::Vector3d& c = object.p_OCom();
  const Eigen::Matrix3d& I = object.I_Com_O();
  char line[600];
  char lateral[80] = "";
  if (object.lateral_friction()) {
    std::snprintf(lateral, sizeof(lateral), ", lateral_friction %.4g (urdf, not used)",
                  *object.lateral_friction());
  }
  std::snprintf(line, sizeof(line),
                "  object: mass %.6g kg (%s)  centre of mass [%.6g, %.6g, %.6g] m (%s)  inertia "
                "[%.4g %.4g %.4g; %.4g %.4g %.4g] kg m^2 (%s)  mu %.4g (scenario%s)  bullet %s "
                "(%zu pieces)\n",
                object.mass_kg(), physics::ToString(object.mass_source()), c.x(), c.y(), c.z(),
                physics::ToString(object.com_source()), I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2),
                I(1, 2), physics::ToString(object.inertia_source()), mu, lateral, ShapeKind(object),
                object.pieces().size());
  return line;
}

}  // namespace bigrasp::plugin
