# Truncated in the middle of a flow mapping.
name: robust_ok
description: Rugby ball, symmetric grasp (Fig. 3a)
mu: 0.4
object:
  shape: ellipsoid
  semi_axes: [0.14, 0.09, 0.09]   # m: 280 mm long, 180 mm across
  weight_n: 2.13858               # the paper's weight: 0.218 kg at g = 9.81 m/s^2
hands:
  - name: right
    urdf: ../../../assets/hands/right_hand.urdf
    base_pose: {xyz: [0.10, -0.125, 0.0], quat_wxyz: [0, 0, 0.70710678118654752, 0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:
        index:  {angl