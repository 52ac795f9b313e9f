# A hand pair in the style of the public Allegro description (tests/physics/data/
# allegro_style_description/urdf/allegro_style_public_{right,left}.urdf): no <inertial>, effort 0
# on every joint, package:// STL visuals, box colliders, tip links link_3.0_tip ... that the
# naming convention reads as fingers "link_3.0" ... . The hand keys below supply all of it.
# Allegro frames: fingers along +z of the root link, the palm faces +x, the thumb is on +y.
# The hands hold the rugby ball as rugby_symmetric does: the right hand from -y with its palm
# facing +y and fingers along -x (index at the bottom), the left hand its mirror image.
# The colliders are the public description's: finger boxes 27.5 mm wide across the flexion axis.
# With them the thumb target of rugby_symmetric (-60, -45) lays the distal box link_15.0 into the
# ball (2.9 mm deep); 5 degrees nearer the equator, (-60, -40), the box clears it.
name: allegro_style_pair
description: Public-description-style Allegro pair (no inertials, effort 0), rugby ball
mu: 0.4
object:
  shape: ellipsoid
  semi_axes: [0.14, 0.09, 0.09]
  weight_n: 2.13858
hands:
  - name: right
    urdf: ../physics/data/allegro_style_description/urdf/allegro_style_public_right.urdf
    package_paths: {allegro_style_description: ../physics/data/allegro_style_description}
    # Root axes in world: x (palm normal) = +y, y = -z, z (fingers) = -x.
    base_pose: {xyz: [0.05, -0.1361, 0.0], quat_wxyz: [0.5, -0.5, -0.5, 0.5]}
    inertia_density_kg_m3: 1100
    effort_limits_nm: 0.7
    fingertips:
      index:  {link: link_3.0_tip, tip_radius_m: 0.012}
      middle: {link: link_7.0_tip, tip_radius_m: 0.012}
      ring:   {link: link_11.0_tip, tip_radius_m: 0.012}
      thumb:  {link: link_15.0_tip, tip_radius_m: 0.012}
    grasp:
      mode: contact_targets
      targets:
        index:  {angles_deg: [-110, -30]}
        middle: {angles_deg: [-115, 0]}
        ring:   {angles_deg: [-110, 30]}
        thumb:  {angles_deg: [-60, -40]}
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
  #   bigrasp export-problem tests/scenario/allegro_style_pair.yaml | bigrasp solve /dev/stdin
  # capacity 13.803 (x the weight); the bound sits 2 % below it.
  # verdict and drift: the same targets as configs/rugby_symmetric.yaml (<= 2 mm, <= 1 deg, no
  # friction violation over the 2 s impedance hold), not fitted to a run. Measured with
  #   bigrasp validate tests/scenario/allegro_style_pair.yaml
  # 5.0e-5 mm, 1.1e-5 deg, force error max 5.9e-5, 0 violations.
  solver_status: optimal
  min_capacity: 13.5
  verdict: pass
  max_translation_mm: 2.0
  max_rotation_deg: 1.0
  max_friction_violations: 0
