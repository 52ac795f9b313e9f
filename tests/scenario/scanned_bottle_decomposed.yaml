# The scanned bottle of scanned_bottle_urdf.yaml given without its URDF: the exact surface as
# mesh_file, its 144-piece decomposition as collision_mesh_file, and the URDF's centre of mass
# and inertia as scenario keys. The meshes are in their own frame M (y up), so the object pose
# turns M +90 deg about x, which puts the bottle where the URDF's <origin rpy> puts it, and the
# targets, centre of mass and inertia are those of scanned_bottle_urdf.yaml written in M:
# p_M = (x_O, z_O, -y_O); `generate_objects.py --check` prints the centre of mass and inertia
# in M. Same hands, same grasp, so the same plan and hold.
name: scanned_bottle_decomposed
description: The scanned bottle from its mesh, its decomposition and its mass properties
mu: 0.4
object:
  shape: mesh
  mesh_file: data/scanned_bottle/meshes/visual.obj
  bullet_shape: convex_decomposition
  mass_kg: 0.31
  center_of_mass: [0.00399933570367, -0.0303442894462, 0.00599963121792]
  inertia: {ixx: 0.0019995605852, iyy: 0.000712944064233, izz: 0.00172985658518,
            ixy: 6.04675717349e-05, ixz: -9.69019886637e-05, iyz: -0.000173444882775}
  pose: {rpy_deg: [90, 0, 0]}
hands:
  - name: right
    urdf: ../../assets/hands/right_hand.urdf
    base_pose: {xyz: [0.07, -0.087, -0.01], quat_wxyz: [0, 0, 0.70710678118654752, 0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:                      # in M
        index:  {point: [-0.045, -0.045, 0.040]}
        middle: {point: [-0.05, -0.010, 0.052]}
        ring:   {point: [-0.045, 0.030, 0.040]}
        thumb:  {point: [0.05, -0.13, 0.02]}
  - name: left
    urdf: ../../assets/hands/left_hand.urdf
    base_pose: {xyz: [0.07, 0.087, -0.035], quat_wxyz: [0, 0, 0.70710678118654752, -0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:
        index:  {point: [-0.045, -0.085, -0.040]}
        middle: {point: [-0.045, -0.040, -0.038]}
        ring:   {point: [-0.05, 0.005, -0.052]}
        thumb:  {point: [0.05, -0.13, -0.025]}
solve: {method: exact, cost: linf}
expect:
  # Measured with the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem tests/scenario/scanned_bottle_pieces.yaml | bigrasp solve /dev/stdin
  # capacity 6.367 (x the weight); the bound sits 2 % below it. (The right thumb's target, below
  # the flat bottom, projects 4 mm from where it does in the URDF scenario: another optimum.)
  # The gravity hold and the robustness suite: the hold targets of configs/ (<= 2 mm, <= 1 deg,
  # no friction violation), not fitted to a run. Measured with
  #   bigrasp validate tests/scenario/scanned_bottle_pieces.yaml --robustness
  # gravity 0.0003 mm, 0.0001 deg; 11 of 11 judged robustness cases pass (the four directions
  # the grasp has no equilibrium for are not judged), moving the bottle at most 0.64 mm and
  # 0.62 deg (push-y); Bullet's shape is collision_mesh_file's 144 pieces.
  solver_status: optimal
  min_capacity: 6.24
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
  robustness_verdict: pass
  min_robustness_passed: 11
  max_robustness_translation_mm: 2.0
  max_robustness_rotation_deg: 1.0
