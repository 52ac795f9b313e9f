# The scanned bottle of tests/scenario/data/scanned_bottle/ (generate_objects.py) from its own
# model.urdf: its <inertial> (0.31 kg, a centre of mass 7 mm off the axis and 28 mm below the
# centroid, a non-diagonal inertia), its y-up meshes turned by <origin rpy>, its 144-piece
# collision mesh and its lateral_friction (0.6, reported; mu 0.4 is what the plan uses), with no
# value copied by hand. The hands and targets are configs/detergent_a.yaml's: the bottle has the
# same 90 x 150 x 250 mm bounding box, and its concave waist is above every contact.
name: scanned_bottle_urdf
description: A scanned bottle from its own model.urdf, held as detergent_a holds the bottle
mu: 0.4
object:
  urdf: data/scanned_bottle/model.urdf
hands:
  - name: right
    urdf: ../../assets/hands/right_hand.urdf
    base_pose: {xyz: [0.07, -0.087, -0.01], quat_wxyz: [0, 0, 0.70710678118654752, 0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:
        index:  {point: [-0.045, -0.040, -0.045]}
        middle: {point: [-0.05, -0.052, -0.010]}
        ring:   {point: [-0.045, -0.040, 0.030]}
        thumb:  {point: [0.05, -0.02, -0.13]}
  - name: left
    urdf: ../../assets/hands/left_hand.urdf
    base_pose: {xyz: [0.07, 0.087, -0.035], quat_wxyz: [0, 0, 0.70710678118654752, -0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:
        index:  {point: [-0.045, 0.040, -0.085]}
        middle: {point: [-0.045, 0.038, -0.040]}
        ring:   {point: [-0.05, 0.052, 0.005]}
        thumb:  {point: [0.05, 0.025, -0.13]}
solve: {method: exact, cost: linf}
expect:
  # Measured with the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem tests/scenario/scanned_bottle_urdf.yaml | bigrasp solve /dev/stdin
  # capacity 6.603 (x the weight of the URDF's 0.31 kg); the bound sits 2 % below it.
  # The gravity hold and the robustness suite: the hold targets of configs/ (<= 2 mm, <= 1 deg,
  # no friction violation), not fitted to a run. Measured with
  #   bigrasp validate tests/scenario/scanned_bottle_urdf.yaml --robustness
  # gravity 0.0005 mm, 0.0004 deg; 11 of 11 judged robustness cases pass (the four directions
  # the grasp has no equilibrium for are not judged), moving the bottle at most 0.58 mm and
  # 0.56 deg (push-y); Bullet's shape is the URDF's 144 pieces.
  solver_status: optimal
  min_capacity: 6.47
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
  robustness_verdict: pass
  min_robustness_passed: 11
  max_robustness_translation_mm: 2.0
  max_robustness_rotation_deg: 1.0
