#pragma once
// The antipodal pinch that several gfo tests solve in closed form: two one-finger
// hands ("left" at x = -0.05 m, "right" at x = +0.05 m) pushing along +-x against a
// weight along -z, one index-finger contact each with a 3-joint Jacobian.
// Equilibrium fixes f_z = W/2 per finger and f_y = 0 and leaves the squeeze s; the
// friction cone needs s >= W / (2 mu).

#include <Eigen/Geometry>

#include "bigrasp/gfo/grasp_problem.h"

namespace bigrasp::gfo::testing {

/// J_left and J_right are the fingers' 3x3 Jacobians J_WC (m); every joint has
/// the limit tau_max_Nm.
inline GraspProblem AntipodalPinch(double mu, double weight_N, double tau_max_Nm,
                                   const Eigen::Matrix3d& J_left, const Eigen::Matrix3d& J_right) {
  GraspProblem p;
  p.mu = mu;
  p.w_e << 0, 0, -weight_N, 0, 0, 0;
  for (int side : {-1, 1}) {
    Contact c;
    c.hand = side < 0 ? "left" : "right";
    c.finger = "index";
    c.p_WC = Eigen::Vector3d(0.05 * side, 0, 0);
    c.nhat_W = Eigen::Vector3d(-side, 0, 0);
    c.J_WC = side < 0 ? J_left : J_right;
    c.tau_max = Eigen::Vector3d::Constant(tau_max_Nm);
    p.contacts.push_back(c);
  }
  return p;
}

}  // namespace bigrasp::gfo::testing
