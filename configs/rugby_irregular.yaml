# Rugby ball, irregular bimanual grasp (after Fig. 3c of the paper).
# The hands face each other across the ball (right on -y, left on +y) but at
# different places along it and at different heights, each turned about its palm
# normal (right 10 deg up, left 8 deg down); the contacts follow no symmetry.
name: rugby_irregular
description: Rugby ball, irregular grasp (Fig. 3c)
mu: 0.4
object:
  shape: ellipsoid
  semi_axes: [0.14, 0.09, 0.09]   # m: 280 mm long, 180 mm across
  weight_n: 2.13858               # the paper's weight: 0.218 kg at g = 9.81 m/s^2
hands:
  - name: right
    urdf: ../assets/hands/right_hand.urdf
    # Palm z (normal) = world +y; palm x (fingers) = world -x tilted 10 deg up (+z).
    base_pose: {xyz: [0.11, -0.125, 0.015], rpy_deg: [90, -10, 180]}
    grasp:
      mode: contact_targets
      targets:
        index:  {angles_deg: [-105, -25]}
        middle: {angles_deg: [-112, 8]}
        ring:   {angles_deg: [-108, 36]}
        thumb:  {angles_deg: [-55, -38]}
  - name: left
    urdf: ../assets/hands/left_hand.urdf
    # Palm z = world -y; palm x = world -x tilted 8 deg down (-z).
    base_pose: {xyz: [0.07, 0.125, -0.01], rpy_deg: [-90, 8, 180]}
    grasp:
      mode: contact_targets
      targets:
        index:  {angles_deg: [122, -35]}
        middle: {angles_deg: [128, -4]}
        ring:   {angles_deg: [116, 24]}
        thumb:  {angles_deg: [75, -48]}
solve: {method: exact, cost: linf}
expect:
  # Measured with the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem configs/rugby_irregular.yaml | bigrasp solve /dev/stdin
  # capacity 13.789 (x the weight) under the planning constraints; the bound sits 2 %
  # below it, above what the IK (1e-6 m) or solver (1e-9) tolerances can move.
  # The gravity hold: the hold targets (<= 2 mm, <= 1 deg, no friction violation), not
  # fitted to a run; measured 0.00041 mm, 0.00017 deg, Kp 1 N m/rad.
  #   bigrasp validate configs/rugby_irregular.yaml --robustness
  # passes 15 of 15 judged robustness cases;
  # the passing ones move the object at most 0.48 mm and 0.35 deg.
  solver_status: optimal
  min_capacity: 13.5
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
  robustness_verdict: pass
  max_robustness_translation_mm: 2.0
  max_robustness_rotation_deg: 1.0
