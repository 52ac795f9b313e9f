# Rugby ball, symmetric bimanual grasp (after Fig. 3a of the paper).
# The ball's long axis is world x; the hands hold it from the -y (right) and
# +y (left) sides with their palms facing it, fingers pointing along -x and the
# thumbs underneath. The left hand's contacts mirror the right hand's through
# the x-z plane, and within each hand the index and ring contacts mirror each
# other through the equator.
name: rugby_symmetric
description: Rugby ball, symmetric grasp (Fig. 3a)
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
    # The mirror of the right hand through the x-z plane.
    base_pose: {xyz: [0.10, 0.125, 0.0], quat_wxyz: [0, 0, 0.70710678118654752, -0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:
        index:  {angles_deg: [110, -30]}
        middle: {angles_deg: [115, 0]}
        ring:   {angles_deg: [110, 30]}
        thumb:  {angles_deg: [60, -45]}
solve: {method: exact, cost: linf}
expect:
  # Measured with the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem configs/rugby_symmetric.yaml | bigrasp solve /dev/stdin
  # capacity 14.538 (x the weight) under the planning constraints; the bound sits 2 %
  # below it, above what the IK (1e-6 m) or solver (1e-9) tolerances can move.
  # The gravity hold: the hold targets (<= 2 mm, <= 1 deg, no friction violation), not
  # fitted to a run; measured 0.00014 mm, 9.7e-05 deg, Kp 1 N m/rad.
  #   bigrasp validate configs/rugby_symmetric.yaml --robustness
  # passes 15 of 15 judged robustness cases;
  # the passing ones move the object at most 0.64 mm and 0.32 deg.
  solver_status: optimal
  min_capacity: 14.2
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
  robustness_verdict: pass
  max_robustness_translation_mm: 2.0
  max_robustness_rotation_deg: 1.0
