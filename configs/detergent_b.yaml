# Detergent bottle, irregular bimanual grasp (after Fig. 4b of the paper).
# The bottle stands upright (its frame: x depth 90 mm, y width 150 mm, z height
# 250 mm, origin at the bounding-box centre, centre of mass 22 mm below it).
# The hands hold it by its narrow sides as in detergent_a, each turned about its
# palm normal by a different angle (right 8 deg, left 10 deg, fingers down) and
# with other contact heights, so the contacts run diagonally along the back edges.
name: detergent_b
description: Detergent bottle, irregular grasp (Fig. 4b)
mu: 0.4
object:
  shape: mesh
  mesh_file: ../assets/objects/detergent_bottle.obj
  weight_n: 2.923                 # the paper's weight: 0.29796 kg at g = 9.81 m/s^2
hands:
  - name: right
    urdf: ../assets/hands/right_hand.urdf
    # Palm z (normal) = world +y; palm x (fingers) = world -x tilted 8 deg down (-z).
    base_pose: {xyz: [0.07, -0.087, -0.02], rpy_deg: [90, 8, 180]}
    grasp:
      mode: contact_targets
      targets:                      # points in the bottle frame, projected onto its surface
        index:  {point: [-0.045, -0.040, -0.060]}
        middle: {point: [-0.045, -0.045, -0.022]}
        ring:   {point: [-0.05, -0.052, 0.012]}
        thumb:  {point: [0.05, -0.015, -0.13]}
  - name: left
    urdf: ../assets/hands/left_hand.urdf
    # Palm z = world -y; palm x = world -x tilted 10 deg down (-z), 5 mm further towards -x.
    base_pose: {xyz: [0.065, 0.087, -0.02], rpy_deg: [-90, 10, 180]}
    grasp:
      mode: contact_targets
      targets:
        index:  {point: [-0.045, 0.040, -0.085]}
        middle: {point: [-0.05, 0.050, -0.045]}
        ring:   {point: [-0.045, 0.038, -0.010]}
        thumb:  {point: [0.05, 0.03, -0.13]}
solve: {method: exact, cost: linf}
expect:
  # Measured with the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem configs/detergent_b.yaml | bigrasp solve /dev/stdin
  # capacity 7.900 (x the weight) under the planning constraints; the bound sits 2 %
  # below it, above what the IK (1e-6 m) or solver (1e-9) tolerances can move.
  # The gravity hold: the hold targets (<= 2 mm, <= 1 deg, no friction violation), not
  # fitted to a run; measured 0.00024 mm, 0.00015 deg, Kp 1 N m/rad.
  #   bigrasp validate configs/detergent_b.yaml --robustness
  # passes 11 of 11 judged robustness cases; not judged: direction+x, direction+y, direction-y, direction+z (no equilibrium);
  # the passing ones move the object at most 3.0 mm and 1.4 deg (push-y; the others at most
  # 1.0 mm), which the suite's verdict (5 mm, 3 deg) bounds: robustness_verdict below.
  solver_status: optimal
  min_capacity: 7.7
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
  robustness_verdict: pass
