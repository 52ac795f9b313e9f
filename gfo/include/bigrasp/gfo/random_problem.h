#pragma once

#include <cstdint>
#include <string>

#include "bigrasp/gfo/grasp_problem.h"

namespace bigrasp::gfo {

/// Options of MakeRandomBimanualProblem(): a seeded, reproducible bimanual grasp
/// of an ellipsoid, as used by the tests and the benchmarks (one generator for both,
/// so that the benchmark times the problems the tests check).
struct RandomProblemOptions {
  std::uint64_t seed = 1;     ///< the same seed gives the same problem on every platform
  int num_contacts = 8;       ///< split between the hands, left gets the extra one if odd
  int num_hands = 2;          ///< hand h's contacts lie around azimuth 180 deg + h*360/num_hands
  int joints_per_finger = 4;  ///< 1 abduction + (joints_per_finger - 1) flexion joints (>= 1)
  Eigen::Vector3d semi_axes_m =
      Eigen::Vector3d(0.085, 0.14, 0.085);  ///< rugby ball, long axis y (m)
  double mu = 0.4;                          ///< friction coefficient (paper, section V)
  double weight_N = 2.13858;          ///< w_e = [0, 0, -weight, 0, 0, 0] (the paper's rugby ball)
  double tau_max_Nm = 0.7;            ///< the same limit for every joint (N m)
  double azimuth_spread_rad = 0.9;    ///< contacts of one hand within +- this of its azimuth
  double elevation_spread_rad = 0.7;  ///< contact elevation within +- this (rad)
  double link_length_m = 0.035;       ///< finger link length; a 3-link finger spans about 0.1 m

  bool IsValid(std::string* why) const;
};

/// Builds a random bimanual grasp of an ellipsoid centred at the origin (the
/// reference point). Contact points lie on the surface, normals are the inward
/// surface normals, and each finger's Jacobian is that of a revolute chain (one
/// abduction axis, then parallel flexion axes) whose tip is the contact point:
/// column k is a_k x (p_C - o_k). Hands are named "left", "right", then "hand2", ...;
/// fingers "f0", "f1", ... within each hand. Throws std::invalid_argument on
/// invalid options. Nothing guarantees the grasp can hold the weight: callers
/// count statuses.
GraspProblem MakeRandomBimanualProblem(const RandomProblemOptions& options);

}  // namespace bigrasp::gfo
