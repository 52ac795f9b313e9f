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
  # solver_status and min_capacity measured on the exported problem with the exact
  # method (gfo::SolveExact + ComputeCapacity; check with
  #   bigrasp export-problem configs/rugby_irregular.yaml | bigrasp solve /dev/stdin):
  # capacity 14.292 (x the weight); the bound sits 2 % below it, above what a
  # change of the IK (1e-6 m) or solver (1e-9) tolerances can move it.
  # verdict and drift: the hold targets for exact-method torques in impedance mode over a
  # 2 s hold (<= 2 mm, <= 1 deg, no friction violation), not fitted to a run. Measured with
  #   bigrasp validate configs/rugby_irregular.yaml
  # (exact sphere-ellipsoid contacts): 0.0014 mm, 0.0012 deg, force error max 0.0010, 0 violations.
  solver_status: optimal
  min_capacity: 14.0
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
