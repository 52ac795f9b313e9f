# mug_handle_cavity.yaml held with 2 ms steps: the start of every hold in 1 ms substeps (validate.start_s,
# docs/robust_planning.md "The start of a hold") keeps its pose case as at 1 ms. Without it
# (validate.start_s: 0) the pose case drops the mug (8725 mm); with it 0.51 mm and 1.14 deg.
# Everything else is mug_handle_cavity.yaml's.
#
# The mug (assets/objects/mug.obj: z up, origin at the centre of its bottom face, handle on +x)
# stretched between its cavity and its handle's loop: the right hand's index and middle
# fingertips inside the cup press outward (-x) on the inner wall, the left hand's middle finger
# passes through the handle's opening and its tip pulls the outer bar (+x) from inside. Friction
# at the three contacts carries the weight. Every contact is on a concave part (inside the mug's
# convex hull by 6 mm or more); with the default Bullet shape, the convex hull, the cavity and
# the opening are solid and the mug is thrown off (tests/plugin/concave_grasp_test.cc asserts
# both). Measured numbers: assets/objects/README.md.
#
# Right hand: mug_cavity_spread.yaml's right hand turned -90 deg about z, on the -x side (palm
# frame: x = world +x, y = world -y, z = world -z), the contacts on facet centres of the inner
# 48-gon at azimuths 138.75 and 221.25 deg, 45 mm above the bottom.
# Left hand: on the +y side at the height of the contact, palm vertical and facing +x (palm frame:
# x = world -y, y = world -z, z = world +x), the middle finger along -y through the opening
# (x 48-78 mm, z 22-83 mm, 12 mm deep), its pad towards +x. Index and ring curled out of the way.
name: mug_handle_cavity_2ms
description: Mug held by its inner wall and by the inside of its handle's loop
mu: 0.4
object:
  shape: mesh
  mesh_file: ../../assets/objects/mug.obj
  mass_kg: 0.3                    # a ceramic mug of this size (mesh volume 1.715e-4 m^3)
  bullet_shape: convex_decomposition
hands:
  - name: right
    urdf: ../../assets/hands/right_hand.urdf
    base_pose: {xyz: [-0.1349, -0.019, 0.100], quat_wxyz: [0, 1, 0, 0]}
    grasp:
      mode: contact_targets
      fingers: [index, middle]
      joint_positions:            # the IK start pose (mug_cavity_spread.yaml's)
        right_index_joint_0: -0.15
        right_index_joint_2: 1.5
        right_index_joint_3: 0.1
        right_middle_joint_0: 0.15
        right_middle_joint_2: 1.5
        right_middle_joint_3: 0.1
        right_ring_joint_1: 1.4
      targets:
        index:  {point: [-0.0255625535, 0.0224177577, 0.045]}
        middle: {point: [-0.0255625535, -0.0224177577, 0.045]}
  - name: left
    urdf: ../../assets/hands/left_hand.urdf
    # 4 mm nearer than the straight finger's reach, so that the finger bends (a straight one
    # cannot move its tip along itself, and the IK stalls there).
    base_pose: {xyz: [0.055, 0.184, 0.045], quat_wxyz: [0.5, -0.5, 0.5, -0.5]}
    grasp:
      mode: contact_targets
      fingers: [middle]
      joint_positions: {left_index_joint_1: 1.4, left_ring_joint_1: 1.4}
      targets:
        middle: {point: [0.078, 0.0, 0.045]}   # the outer bar's inner face, mid-depth
solve: {method: exact, cost: linf}
expect:
  # solver_status and min_capacity measured on the exported problem with the exact method and
  # the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem tests/scenario/mug_handle_cavity.yaml | bigrasp solve /dev/stdin
  # capacity 1.509 (x the weight), Phi_0 0.6626: the left middle finger's MCP, 0.464 of 0.7 N m,
  # as its nearly straight finger presses 4.0 N along +x; the bound sits 2 % below it.
  # The gravity hold and the robustness suite: the hold targets of configs/ (<= 2 mm, <= 1 deg,
  # no friction violation), not fitted to a run. Measured with
  #   bigrasp validate tests/scenario/mug_handle_cavity.yaml --robustness
  # gravity 1.6e-5 mm, 1.5e-5 deg, force error 1.9e-6, no unplanned contact, Kp 1 N m/rad;
  # 15 of 15 judged robustness cases pass, moving the mug at most 0.90 mm (push-x). The pose
  # case turns it 1.16 deg, within the suite's 3 deg but above the 1 deg the other scenarios are
  # held to, so the rotation over the robustness cases is not bounded here beyond the verdict.
  solver_status: optimal
  min_capacity: 1.48
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
  robustness_verdict: pass
  min_robustness_passed: 15
  max_robustness_translation_mm: 2.0
validate: {time_step_s: 0.002}
