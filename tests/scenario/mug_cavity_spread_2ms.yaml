# mug_cavity_spread.yaml held with 2 ms steps: the start of every hold in 1 ms substeps (validate.start_s,
# docs/robust_planning.md "The start of a hold") keeps its pose case as at 1 ms. Without it
# (validate.start_s: 0) the pose case turns the mug 1.57 deg; with it 0.47 mm and 0.59 deg.
# Everything else is mug_cavity_spread.yaml's.
#
# The mug (assets/objects/mug.obj: z up, origin at the centre of its bottom face, handle on +x)
# held from inside its cavity: the index and middle fingertips of each hand are inside the cup
# and press outward on the inner wall (a concave surface), the right hand's on the -y half, the
# left hand's on the +y half. No contact is on the outside: every planned contact lies inside the
# mug's convex hull (a wall thickness, 6 mm, or more), so the grasp exists only on the concave
# part. Bullet sees the cavity through object.bullet_shape: convex_decomposition; with the default
# convex_hull the cavity is solid for every hand link but the tip spheres and the mug is
# thrown off (tests/plugin/concave_grasp_test.cc asserts both). Measured numbers:
# assets/objects/README.md.
#
# Hands: palms face down (-z) above the rim, outside the mug, fingers pointing to the mug's axis
# (right palm frame: x = world +y, y = world +x, z = world -z; the left hand is its mirror image
# through the x-z plane). Each finger's proximal link runs level over the rim (5 mm above it), the
# middle and distal links hang down into the cavity, and the pad of the tip pushes back towards
# the hand, i.e. out against the near wall.
name: mug_cavity_spread_2ms
description: Mug held from inside its cavity, four fingertips pressing outward on the inner wall
mu: 0.4
object:
  shape: mesh
  mesh_file: ../../assets/objects/mug.obj
  mass_kg: 0.3                    # a ceramic mug of this size (mesh volume 1.715e-4 m^3)
  bullet_shape: convex_decomposition
hands:
  - name: right
    urdf: ../../assets/hands/right_hand.urdf
    base_pose: {xyz: [0.019, -0.1349, 0.100], quat_wxyz: [0, 0.70710678118654752, 0.70710678118654752, 0]}
    grasp:
      mode: contact_targets
      fingers: [index, middle]
      # The IK start pose: fingers bent 1.5 rad at the middle joint (into the cup), index and
      # middle abducted towards each other; the ring finger curled down outside the mug, out of
      # the other hand's way; the thumb at zero, in the palm plane, 140 mm from the mug.
      joint_positions:
        right_index_joint_0: -0.15
        right_index_joint_2: 1.5
        right_index_joint_3: 0.1
        right_middle_joint_0: 0.15
        right_middle_joint_2: 1.5
        right_middle_joint_3: 0.1
        right_ring_joint_1: 1.4
      # Points on the inner wall (radius 34 mm) 45 mm above the bottom, at the centres of two
      # facets of the 48-gon (azimuths 228.75 and 311.25 deg): on a facet's centre the 12 mm tip
      # touches that facet alone (a tip placed on a concave edge overlaps the next facet).
      targets:
        index:  {point: [-0.0224177577, -0.0255625535, 0.045]}
        middle: {point: [0.0224177577, -0.0255625535, 0.045]}
  - name: left
    urdf: ../../assets/hands/left_hand.urdf
    base_pose: {xyz: [0.019, 0.1349, 0.100], quat_wxyz: [0, 0.70710678118654752, -0.70710678118654752, 0]}
    grasp:
      mode: contact_targets
      fingers: [index, middle]
      joint_positions:
        left_index_joint_0: -0.15
        left_index_joint_2: 1.5
        left_index_joint_3: 0.1
        left_middle_joint_0: 0.15
        left_middle_joint_2: 1.5
        left_middle_joint_3: 0.1
        left_ring_joint_1: 1.4
      targets:                    # azimuths 131.25 and 48.75 deg
        index:  {point: [-0.0224177577, 0.0255625535, 0.045]}
        middle: {point: [0.0224177577, 0.0255625535, 0.045]}
solve: {method: exact, cost: linf}
expect:
  # solver_status and min_capacity measured on the exported problem with the exact method and
  # the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem tests/scenario/mug_cavity_spread.yaml | bigrasp solve /dev/stdin
  # capacity 4.867 (x the weight), Phi_0 0.2055; the bound sits 2 % below it.
  # The gravity hold and the robustness suite: the hold targets of configs/ (<= 2 mm, <= 1 deg,
  # no friction violation), not fitted to a run. Measured with
  #   bigrasp validate tests/scenario/mug_cavity_spread.yaml --robustness
  # gravity 6.9e-6 mm, 2.7e-6 deg, force error 2.1e-6, no unplanned contact, Kp 1 N m/rad;
  # 15 of 15 judged robustness cases pass, moving the mug at most 0.51 mm (push+y) and 0.59 deg
  # (pose).
  solver_status: optimal
  min_capacity: 4.77
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
  robustness_verdict: pass
  min_robustness_passed: 15
  max_robustness_translation_mm: 2.0
  max_robustness_rotation_deg: 1.0
validate: {time_step_s: 0.002}
