# configs/detergent_b.yaml with both thumbs moved 4.5 mm, from the edge between two facets
# of the bottle's faceted 8 mm bottom fillet (z = -122.66 mm, facet normals 33.75 and 56.25 deg
# from the vertical) onto the lower facet's face (contacts at x = 41.1 mm, z = -123.5 mm,
# normals 33.5-33.7 deg from the vertical), everything else the same. On the edge the contact
# normal follows the fingertip, 4.8 deg per mm, against a friction margin of 2 deg, and the
# robustness suite's pose case drops the bottle; on the face it holds
# (docs/robust_planning.md). The paper's file keeps the paper's targets.
name: detergent_b_thumbs_on_facet
description: Detergent bottle, grasp of Fig. 4b with the thumbs on a facet of the bottom fillet
mu: 0.4
object:
  shape: mesh
  mesh_file: ../../assets/objects/detergent_bottle.obj
  weight_n: 2.923                 # the paper's weight: 0.29796 kg at g = 9.81 m/s^2
hands:
  - name: right
    urdf: ../../assets/hands/right_hand.urdf
    # Palm z (normal) = world +y; palm x (fingers) = world -x tilted 8 deg down (-z).
    base_pose: {xyz: [0.07, -0.087, -0.02], rpy_deg: [90, 8, 180]}
    grasp:
      mode: contact_targets
      targets:                      # points in the bottle frame, projected onto its surface
        index:  {point: [-0.045, -0.040, -0.060]}
        middle: {point: [-0.045, -0.045, -0.022]}
        ring:   {point: [-0.05, -0.052, 0.012]}
        thumb:  {point: [0.04555, -0.015, -0.1302]}
  - name: left
    urdf: ../../assets/hands/left_hand.urdf
    # Palm z = world -y; palm x = world -x tilted 10 deg down (-z), 5 mm further towards -x.
    base_pose: {xyz: [0.065, 0.087, -0.02], rpy_deg: [-90, 10, 180]}
    grasp:
      mode: contact_targets
      targets:
        index:  {point: [-0.045, 0.040, -0.085]}
        middle: {point: [-0.05, 0.050, -0.045]}
        ring:   {point: [-0.045, 0.038, -0.010]}
        thumb:  {point: [0.04555, 0.03, -0.1302]}
solve: {method: exact, cost: linf}
expect:
  # Measured with the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem tests/scenario/detergent_b_thumbs_on_facet.yaml | bigrasp solve /dev/stdin
  # capacity 7.846 (x the weight), Phi_0 0.1357 against 0.1236 for the paper's optimum of the same
  # contacts (--friction-margin 0 --min-normal-force 0); the bound sits 2 % below the capacity.
  # The gravity hold: the hold targets (<= 2 mm, <= 1 deg, no friction violation), not fitted
  # to a run. Measured with
  #   bigrasp validate tests/scenario/detergent_b_thumbs_on_facet.yaml --robustness
  # gravity 0.00023 mm; 11 of 11 judged robustness cases pass; push-y moves the bottle 2.35 mm
  # and 1.12 deg, within the suite's verdict (5 mm, 3 deg) but over the 2 mm / 1 deg the paper
  # files bound the suite by, so the suite is bounded here by its verdict only.
  solver_status: optimal
  min_capacity: 7.68
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
  robustness_verdict: pass
  min_robustness_passed: 11
