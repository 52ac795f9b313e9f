#pragma once

// Test-only: small URDFs described in C++, written to temporary files, with an independent
// reference forward kinematics (plain Eigen, URDF conventions) to check the loader against.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace bigrasp::physics::testing {

struct TestLink {
  std::string name;
  bool has_inertial = true;
  double mass = 0.1;
  Eigen::Vector3d com_xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_rpy = Eigen::Vector3d::Zero();
  // ixx, ixy, ixz, iyy, iyz, izz in the <inertial><origin> frame (kg m^2)
  std::array<double, 6> inertia{1e-4, 0, 0, 1e-4, 0, 1e-4};
  std::optional<double> sphere_radius;
  Eigen::Vector3d sphere_xyz = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> box_size;
  Eigen::Vector3d box_xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_rpy = Eigen::Vector3d::Zero();
  std::string extra_xml;  // verbatim extra children of <link> (e.g. a mesh collision)
};

struct TestJoint {
  std::string name, type, parent, child;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = -1.0, upper = 1.0, effort = 0.7;
};

struct TestRobot {
  std::string name = "test_robot";
  std::vector<TestLink> links;
  std::vector<TestJoint> joints;
};

inline std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(17);
  s << v.x() << " " << v.y() << " " << v.z();
  return s.str();
}

inline std::string ToUrdf(const TestRobot& robot) {
  std::ostringstream s;
  s.precision(17);
  s << "<?xml version=\"1.0\"?>\n<robot name=\"" << robot.name << "\">\n";
  for (const TestLink& l : robot.links) {
    s << "  <link name=\"" << l.name << "\">\n";
    if (l.has_inertial) {
      s << "    <inertial><origin xyz=\"" << Vec(l.com_xyz) << "\" rpy=\"" << Vec(l.com_rpy)
        << "\"/><mass value=\"" << l.mass << "\"/><inertia ixx=\"" << l.inertia[0] << "\" ixy=\""
        << l.inertia[1] << "\" ixz=\"" << l.inertia[2] << "\" iyy=\"" << l.inertia[3] << "\" iyz=\""
        << l.inertia[4] << "\" izz=\"" << l.inertia[5] << "\"/></inertial>\n";
    }
    if (l.sphere_radius) {
      s << "    <collision><origin xyz=\"" << Vec(l.sphere_xyz)
        << "\" rpy=\"0 0 0\"/><geometry><sphere radius=\"" << *l.sphere_radius
        << "\"/></geometry></collision>\n";
    }
    if (l.box_size) {
      s << "    <collision><origin xyz=\"" << Vec(l.box_xyz) << "\" rpy=\"" << Vec(l.box_rpy)
        << "\"/><geometry><box size=\"" << Vec(*l.box_size) << "\"/></geometry></collision>\n";
    }
    s << l.extra_xml << "  </link>\n";
  }
  for (const TestJoint& j : robot.joints) {
    s << "  <joint name=\"" << j.name << "\" type=\"" << j.type << "\">\n    <parent link=\""
      << j.parent << "\"/><child link=\"" << j.child << "\"/>\n    <origin xyz=\"" << Vec(j.xyz)
      << "\" rpy=\"" << Vec(j.rpy) << "\"/>\n";
    if (j.type != "fixed") s << "    <axis xyz=\"" << Vec(j.axis) << "\"/>\n";
    if (j.type == "revolute" || j.type == "prismatic") {
      s << "    <limit lower=\"" << j.lower << "\" upper=\"" << j.upper << "\" effort=\""
        << j.effort << "\" velocity=\"5\"/>\n";
    }
    s << "  </joint>\n";
  }
  s << "</robot>\n";
  return s.str();
}

/// Writes `content` to a fresh file in the test temp directory and returns its path.
inline std::string WriteTempFile(const std::string& name, const std::string& content) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "bigrasp_loader_tests";
  const std::filesystem::path path = dir / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << content;
  return path.string();
}

/// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
inline Eigen::Matrix3d Rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

inline Eigen::Isometry3d Pose(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Rpy(rpy);
  X.translation() = xyz;
  return X;
}

/// Reference forward kinematics with URDF semantics: X_WC = X_WP * X_PJ * Motion(q).
inline std::map<std::string, Eigen::Isometry3d> ReferenceFk(
    const TestRobot& robot, const Eigen::Isometry3d& X_WR, const std::map<std::string, double>& q) {
  std::map<std::string, Eigen::Isometry3d> X_W;
  X_W[robot.links.front().name] = X_WR;
  bool progress = true;
  while (progress) {
    progress = false;
    for (const TestJoint& j : robot.joints) {
      if (X_W.count(j.child) || !X_W.count(j.parent)) continue;
      Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
      const double qj = q.count(j.name) ? q.at(j.name) : 0.0;
      if (j.type == "revolute" || j.type == "continuous") {
        motion.linear() = Eigen::AngleAxisd(qj, j.axis.normalized()).toRotationMatrix();
      } else if (j.type == "prismatic") {
        motion.translation() = qj * j.axis.normalized();
      }
      X_W[j.child] = X_W[j.parent] * Pose(j.xyz, j.rpy) * motion;
      progress = true;
    }
  }
  return X_W;
}

/// A tree exercising every supported joint type, rotated joint origins, non-unit axes, offset
/// and rotated non-diagonal inertias, fixed links and two sphere-tipped leaves:
///   base -j1(revolute, axis 0 0 2)-> l1 -j2(prismatic, axis 1 1 0)-> l2 -j3(fixed)-> l3
///        -j4(continuous, axis 0 1 0)-> l4 (sphere "finger A")
///   base -j5(revolute, axis 1 0 0)-> l5 -j6(revolute)-> a_tip (sphere "finger B")
inline TestRobot TestTree() {
  TestRobot r;
  r.name = "tree";
  TestLink base;
  base.name = "base";
  base.mass = 0.5;
  base.com_xyz = {0.01, -0.02, 0.03};
  base.com_rpy = {0.2, 0.1, -0.3};
  base.inertia = {2e-3, 1e-4, -2e-4, 3e-3, 3e-4, 4e-3};
  base.box_size = Eigen::Vector3d(0.1, 0.08, 0.03);
  base.box_xyz = {0, 0, -0.02};
  TestLink l1;
  l1.name = "l1";
  l1.mass = 0.05;
  l1.com_xyz = {0.02, 0.005, -0.004};
  l1.com_rpy = {0.7, -0.4, 1.1};
  l1.inertia = {3e-5, 4e-6, -2e-6, 2e-5, 5e-6, 1.5e-5};
  TestLink l2;
  l2.name = "l2";
  l2.mass = 0.03;
  l2.com_xyz = {0.015, 0.0, 0.002};
  l2.inertia = {1e-5, -1e-6, 0, 1.2e-5, 2e-6, 9e-6};
  TestLink l3;
  l3.name = "l3";
  l3.mass = 0.02;
  l3.com_xyz = {0.01, 0.003, 0};
  l3.com_rpy = {-0.5, 0.3, 0.2};
  l3.inertia = {4e-6, 1e-7, 2e-7, 5e-6, -3e-7, 6e-6};
  TestLink l4;
  l4.name = "l4";
  l4.mass = 0.015;
  l4.com_xyz = {0.012, -0.001, 0.001};
  l4.inertia = {2e-6, 0, 1e-7, 3e-6, 0, 2.5e-6};
  l4.sphere_radius = 0.01;
  l4.sphere_xyz = {0.025, 0.0, 0.002};
  TestLink l5;
  l5.name = "l5";
  l5.mass = 0.04;
  l5.com_xyz = {0.0, 0.02, 0.0};
  l5.com_rpy = {0.1, 0.2, 0.3};
  l5.inertia = {1e-5, 2e-6, 1e-6, 1.1e-5, -1e-6, 1.3e-5};
  TestLink tip;
  tip.name = "b_tip";
  tip.mass = 0.01;
  tip.com_xyz = {0.0, 0.01, 0.0};
  tip.inertia = {6e-7, 0, 0, 6e-7, 0, 6e-7};
  tip.sphere_radius = 0.012;
  tip.sphere_xyz = {0.0, 0.015, 0.001};
  r.links = {base, l1, l2, l3, l4, l5, tip};

  TestJoint j1{"j1", "revolute", "base", "l1"};
  j1.xyz = {0.05, 0.02, 0.01};
  j1.rpy = {0.3, -0.2, 0.5};
  j1.axis = {0, 0, 2};
  j1.lower = -1.5;
  j1.upper = 1.5;
  TestJoint j2{"j2", "prismatic", "l1", "l2"};
  j2.xyz = {0.04, 0.0, 0.005};
  j2.rpy = {0.0, 0.4, 0.0};
  j2.axis = {1, 1, 0};
  j2.lower = -0.02;
  j2.upper = 0.03;
  TestJoint j3{"j3", "fixed", "l2", "l3"};
  j3.xyz = {0.03, -0.01, 0.0};
  j3.rpy = {0.2, 0.0, -0.6};
  TestJoint j4{"j4", "continuous", "l3", "l4"};
  j4.xyz = {0.02, 0.0, 0.0};
  j4.rpy = {0.0, 0.0, 0.25};
  j4.axis = {0, 1, 0};
  TestJoint j5{"j5", "revolute", "base", "l5"};
  j5.xyz = {-0.03, 0.04, 0.0};
  j5.rpy = {-0.4, 0.0, 1.2};
  j5.axis = {1, 0, 0};
  TestJoint j6{"j6", "revolute", "l5", "b_tip"};
  j6.xyz = {0.0, 0.035, 0.0};
  j6.rpy = {0.0, 0.3, 0.0};
  j6.axis = {0.3, 0.0, -0.9};
  r.joints = {j1, j2, j3, j4, j5, j6};
  return r;
}

/// Path of a checked-in file, or "" if it is not there (yet).
inline std::string SourceFile(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(BIGRASP_SOURCE_DIR) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

}  // namespace bigrasp::physics::testing
