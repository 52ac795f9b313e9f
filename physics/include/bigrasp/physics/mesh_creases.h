#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "bigrasp/gfo/internal/math_constants.h"
#include "bigrasp/physics/triangle_mesh.h"

namespace bigrasp::physics {

/// The rule that keeps contact targets off the convex creases of a faceted mesh
/// (GraspSetup::creases).
///
/// On a convex crease (an edge where two triangles meet at an angle) a fingertip sphere touches
/// the edge itself, and the contact normal follows the fingertip's centre: it turns by 1 / r rad
/// per metre that the centre moves across the edge (r the fingertip radius: 4.8 deg/mm for a
/// 12 mm tip), up to the crease's angle. A friction margin covers a small turn only (2.0 deg of
/// cone angle for mu 0.4 and a margin of 0.1), so a force planned on a crease leaves its cone as
/// soon as the object is a little off its planned pose. On a face the normal stays the face's
/// while the contact stays on it.
struct CreaseClearance {
  /// Distance every contact point keeps from the convex creases (m); 0 turns the rule off.
  /// Nominal 1.5 mm: how far a contact 0.11 m from the centre of mass moves when the object is
  /// 0.5 mm and 0.5 deg off its planned pose (0.5 mm + 0.11 m x 0.0087 rad), the pose error a
  /// real hand meets and the validator's robustness suite applies. Finite, >= 0.
  double clearance_m = 1.5e-3;
  /// An edge is a crease when the normals of its two triangles differ by more than this (rad).
  /// Nominal 2 deg: the cone angle the default friction margin (0.1) leaves at mu 0.4
  /// (atan 0.4 - atan 0.36); a smaller turn alone cannot take a planned force out of the true
  /// cone. In (0, pi).
  double min_angle_rad = 2.0 * bigrasp::internal::kPi / 180.0;

  bool IsValid(std::string* why) const;
};

/// Where MeshCreases::Place put a contact point.
struct CreasePlacement {
  Eigen::Vector3d p_OS = Eigen::Vector3d::Zero();  ///< the point on the surface (m, frame O)
  int triangle = -1;                               ///< a triangle that holds it
  /// Its distance to the nearest convex crease (m); infinity when there is none.
  double clearance_m = 0.0;
  double shift_m = 0.0;  ///< how far it is from the point given to Place (m); 0 if not moved
};

/// The convex creases of a closed triangle mesh (frame O), and the placement of contact points
/// away from them. Built once per mesh (the edge adjacency: linear in the mesh); const calls are
/// thread-safe.
class MeshCreases {
 public:
  explicit MeshCreases(const TriangleMesh& mesh_O);

  /// Distance from p_O to the nearest convex crease whose angle exceeds min_angle_rad (m);
  /// infinity when the mesh has none.
  double Clearance(const Eigen::Vector3d& p_O, double min_angle_rad) const;

  /// The number of convex creases whose angle exceeds min_angle_rad.
  int NumConvexCreases(double min_angle_rad) const;

  /// The contact point for a target whose closest surface point is p_OS (on the surface, to
  /// 1e-9 m): p_OS itself when it keeps rule.clearance_m from every convex crease (bit for bit);
  /// otherwise the nearest point of the smooth patch under it (the triangles joined to it
  /// without a crease, within 3 x clearance_m of p_OS) that does, or, on a patch narrower
  /// than twice the clearance, the point of that patch farthest from the creases. When p_OS
  /// lies on a crease, the patch is that of the triangle at p_OS whose normal is closest to
  /// hint_O (an outward direction: the target's offset from the surface, or the normal there;
  /// ties to the lowest triangle index). Found on a grid of clearance_m / 8 in the patch's
  /// plane, so the point is within that step of the exact nearest one. Throws
  /// std::invalid_argument for an invalid rule, non-finite input or p_OS off the surface.
  CreasePlacement Place(const Eigen::Vector3d& p_OS, const Eigen::Vector3d& hint_O,
                        const CreaseClearance& rule) const;

 private:
  struct Edge {
    int a = -1, b = -1;      // vertices
    int t0 = -1, t1 = -1;    // the two triangles (t1 = -1 on an open or non-manifold edge)
    double angle_rad = 0.0;  // between the two face normals
    bool convex = false;     // the solid angle at the edge is below pi
  };
  bool IsCrease(const Edge& e, double min_angle_rad) const;
  bool IsConvexCrease(const Edge& e, double min_angle_rad) const;
  double TriangleDistance(const Eigen::Vector3d& p, int t, Eigen::Vector3d* closest) const;

  TriangleMesh mesh_;
  std::vector<Eigen::Vector3d> face_normals_;  // outward unit (zero for a degenerate one)
  std::vector<Edge> edges_;
  std::vector<std::array<int, 3>> triangle_edges_;  // edge (k, k+1 mod 3) of each triangle
};

}  // namespace bigrasp::physics
