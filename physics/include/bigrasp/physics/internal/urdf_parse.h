#pragma once
// Internal to bigrasp::physics: parsing a URDF file with urdfdom into one-line errors, shared by
// the hand loader (urdf_loader.cc) and the object loader (object_urdf.cc).

#include <urdf_model/model.h>
#include <urdf_model/pose.h>
#include <urdf_world/types.h>

#include <Eigen/Geometry>
#include <map>
#include <string>

namespace bigrasp::physics::internal {

/// Parses `path` with urdfdom. urdfdom's warnings and errors are held back while it parses: a
/// file that does not parse throws UrdfError with them on one line ("PATH: malformed URDF: ...");
/// for a file that parses they are printed as urdfdom would. Thread-safe.
urdf::ModelInterfaceSharedPtr ParseUrdfOrThrow(const std::string& path);

/// A urdfdom pose as a rigid transform (the quaternion normalised).
Eigen::Isometry3d ToIsometry(const urdf::Pose& pose);

/// Joint names in the order the file lists them (urdfdom keeps joints in a name-sorted map), as
/// name -> rank; empty when the file does not read as XML.
std::map<std::string, int> JointFileOrder(const std::string& path);

}  // namespace bigrasp::physics::internal
