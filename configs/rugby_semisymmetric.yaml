# Rugby ball, semi-symmetric bimanual grasp (after Fig. 3b of the paper).
# The right hand is placed and set up exactly as in rugby_symmetric.yaml. The
# left hand still faces it from the +y side, but sits 30 mm further towards
# the ball's -x end and its contacts are rearranged: the grasp is symmetric
# within the right hand only.
name: rugby_semisymmetric
description: Rugby ball, semi-symmetric grasp (Fig. 3b)
mu: 0.4
object:
  shape: ellipsoid
  semi_axes: [0.14, 0.09, 0.09]   # m: 280 mm long, 180 mm across
  weight_n: 2.13858               # the paper's weight: 0.218 kg at g = 9.81 m/s^2
hands:
  - name: right
    urdf: ../assets/hands/right_hand.urdf
    # Palm frame: x (towards the fingers) = world -x, z (palm normal) = world +y.
    base_pose: {xyz: [0.10, -0.125, 0.0], quat_wxyz: [0, 0, 0.70710678118654752, 0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:
        index:  {angles_deg: [-110, -30]}   # azimuth from +x about z, elevation
        middle: {angles_deg: [-115, 0]}
        ring:   {angles_deg: [-110, 30]}
        thumb:  {angles_deg: [-60, -45]}
  - name: left
    urdf: ../assets/hands/left_hand.urdf
    # Palm frame: x = world -x, z = world -y (the mirror of the right hand), 30 mm along -x.
    base_pose: {xyz: [0.07, 0.125, 0.0], quat_wxyz: [0, 0, 0.70710678118654752, -0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:
        index:  {angles_deg: [125, -20]}
        middle: {angles_deg: [130, 10]}
        ring:   {angles_deg: [122, 38]}
        thumb:  {angles_deg: [72, -40]}
solve: {method: exact, cost: linf}
expect:
  # Measured with the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem configs/rugby_semisymmetric.yaml | bigrasp solve /dev/stdin
  # capacity 12.178 (x the weight) under the planning constraints; the bound sits 2 %
  # below it, above what the IK (1e-6 m) or solver (1e-9) tolerances can move.
  # The gravity hold: the hold targets (<= 2 mm, <= 1 deg, no friction violation), not
  # fitted to a run; measured 0.00012 mm, 0.00011 deg, Kp 1 N m/rad.
  #   bigrasp validate configs/rugby_semisymmetric.yaml --robustness
  # passes 15 of 15 judged robustness cases;
  # the passing ones move the object at most 0.73 mm and 0.28 deg.
  solver_status: optimal
  min_capacity: 11.9
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
  robustness_verdict: pass
  max_robustness_translation_mm: 2.0
  max_robustness_rotation_deg: 1.0
