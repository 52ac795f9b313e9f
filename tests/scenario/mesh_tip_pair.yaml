# A right hand whose fingertips are collision meshes (tests/physics/data/leap_style_description/
# robot.urdf, the style of the LEAP hand's description: inertials and efforts given, STL
# colliders, no sphere, fingertip links fingertip, fingertip_2, fingertip_3, thumb_fingertip with
# their pads 27 to 42 mm from the link origin). `fingertips: auto` fits a sphere to each pad; the
# fingers are named after their links. Its kinematics and sections are the public Allegro
# description's, so it holds the rugby ball as tests/scenario/allegro_style_pair.yaml does, with
# that file's left hand.
name: mesh_tip_pair
description: A mesh-fingertip hand (fingertips fitted) and the public-style Allegro left hand, rugby ball
mu: 0.4
object:
  shape: ellipsoid
  semi_axes: [0.14, 0.09, 0.09]
  weight_n: 2.13858
hands:
  - name: right
    urdf: ../physics/data/leap_style_description/robot.urdf
    # Root axes in world: x (palm normal) = +y, y = -z, z (fingers) = -x.
    base_pose: {xyz: [0.05, -0.1361, 0.0], quat_wxyz: [0.5, -0.5, -0.5, 0.5]}
    fingertips: auto
    grasp:
      mode: contact_targets
      targets:
        fingertip:       {angles_deg: [-110, -30]}
        fingertip_2:     {angles_deg: [-115, 0]}
        fingertip_3:     {angles_deg: [-110, 30]}
        thumb_fingertip: {angles_deg: [-60, -40]}
  - name: left
    urdf: ../physics/data/allegro_style_description/urdf/allegro_style_public_left.urdf
    package_paths: {allegro_style_description: ../physics/data/allegro_style_description}
    # The mirror image of the right hand through the world x-z plane.
    base_pose: {xyz: [0.05, 0.1361, 0.0], quat_wxyz: [0.5, 0.5, -0.5, -0.5]}
    mass_kg: 1.08
    effort_limits_nm:
      joint_0.0: 0.7
      joint_1.0: 0.7
      joint_2.0: 0.7
      joint_3.0: 0.7
      joint_4.0: 0.7
      joint_5.0: 0.7
      joint_6.0: 0.7
      joint_7.0: 0.7
      joint_8.0: 0.7
      joint_9.0: 0.7
      joint_10.0: 0.7
      joint_11.0: 0.7
      joint_12.0: 0.7
      joint_13.0: 0.7
      joint_14.0: 0.7
      joint_15.0: 0.7
    fingertips:
      index:  {link: link_3.0_tip, tip_radius_m: 0.012}
      middle: {link: link_7.0_tip, tip_radius_m: 0.012}
      ring:   {link: link_11.0_tip, tip_radius_m: 0.012}
      thumb:  {link: link_15.0_tip, tip_radius_m: 0.012}
    grasp:
      mode: contact_targets
      targets:
        index:  {angles_deg: [110, -30]}
        middle: {angles_deg: [115, 0]}
        ring:   {angles_deg: [110, 30]}
        thumb:  {angles_deg: [60, -40]}
solve: {method: exact, cost: linf}
expect:
  # solver_status and min_capacity measured on the exported problem with the exact method and
  # the default planning (friction margin 0.1, minimum normal force 0.2 N):
  #   bigrasp export-problem tests/scenario/mesh_tip_pair.yaml | bigrasp solve /dev/stdin
  # capacity 16.171 (x the weight); the bound sits 2 % below it.
  # verdict and drift: the targets of allegro_style_pair.yaml (<= 2 mm, <= 1 deg, no friction
  # violation over the 2 s impedance hold), not fitted to a run. Measured with
  #   bigrasp validate tests/scenario/mesh_tip_pair.yaml
  # 4.8e-5 mm, 1.7e-5 deg, force error max 9.2e-5, 0 violations.
  solver_status: optimal
  min_capacity: 15.8
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
