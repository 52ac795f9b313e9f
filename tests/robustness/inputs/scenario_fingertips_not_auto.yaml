# Robustness: scenario_ok.yaml with fingertips given as a word other than auto.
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
    fingertips: fit
    grasp:
      mode: contact_targets
      targets:
        index:  {angles_deg: [-110, -30]}   # azimuth from +x about z, elevation
        middle: {angles_deg: [-115, 0]}
        ring:   {angles_deg: [-110, 30]}
        thumb:  {angles_deg: [-60, -45]}
  - name: left
    urdf: ../../../assets/hands/left_hand.urdf
    base_pose: {xyz: [0.10, 0.125, 0.0], quat_wxyz: [0, 0, 0.70710678118654752, -0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:
        index:  {angles_deg: [110, -30]}
        middle: {angles_deg: [115, 0]}
        ring:   {angles_deg: [110, 30]}
        thumb:  {angles_deg: [60, -45]}
solve: {method: exact, cost: linf}
