# Detergent bottle, irregular bimanual grasp (after Fig. 4c of the paper).
# The bottle stands upright (its frame: x depth 90 mm, y width 150 mm, z height
# 250 mm, origin at the bounding-box centre, centre of mass 22 mm below it).
# The hands hold it by its narrow sides at very different heights: the right
# hand high, its thumb on the front face; the left hand low, its thumb hooked
# under the front bottom edge.
name: detergent_c
description: Detergent bottle, irregular grasp (Fig. 4c)
mu: 0.4
object:
  shape: mesh
  mesh_file: ../assets/objects/detergent_bottle.obj
  weight_n: 2.923                 # the paper's weight: 0.29796 kg at g = 9.81 m/s^2
hands:
  - name: right
    urdf: ../assets/hands/right_hand.urdf
    # Palm frame: x (towards the fingers) = world -x, z (palm normal) = world +y; high up.
    base_pose: {xyz: [0.075, -0.087, 0.005], quat_wxyz: [0, 0, 0.70710678118654752, 0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:                      # points in the bottle frame, projected onto its surface
        index:  {point: [-0.05, -0.052, -0.035]}
        middle: {point: [-0.045, -0.040, 0.005]}
        ring:   {point: [-0.045, -0.042, 0.040]}
        thumb:  {point: [0.045, -0.010, -0.075]}
  - name: left
    urdf: ../assets/hands/left_hand.urdf
    # Palm frame: x = world -x, z = world -y; 45 mm lower than the right hand.
    base_pose: {xyz: [0.065, 0.087, -0.04], quat_wxyz: [0, 0, 0.70710678118654752, -0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:
        index:  {point: [-0.045, 0.038, -0.095]}
        middle: {point: [-0.045, 0.042, -0.050]}
        ring:   {point: [-0.05, 0.052, -0.012]}
        thumb:  {point: [0.05, 0.02, -0.13]}
solve: {method: exact, cost: linf}
expect:
  # Measured with the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem configs/detergent_c.yaml | bigrasp solve /dev/stdin
  # capacity 6.810 (x the weight) under the planning constraints; the bound sits 2 %
  # below it, above what the IK (1e-6 m) or solver (1e-9) tolerances can move.
  # The gravity hold: the hold targets (<= 2 mm, <= 1 deg, no friction violation), not
  # fitted to a run; measured 0.00011 mm, 9.8e-05 deg, Kp 1 N m/rad.
  #   bigrasp validate configs/detergent_c.yaml --robustness
  # passes 15 of 15 judged robustness cases;
  # the passing ones move the object at most 1.1 mm and 0.72 deg.
  solver_status: optimal
  min_capacity: 6.6
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
  robustness_verdict: pass
  max_robustness_translation_mm: 2.0
  max_robustness_rotation_deg: 1.0
