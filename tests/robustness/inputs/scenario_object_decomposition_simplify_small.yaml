# object.decomposition.simplify_to_triangles below its minimum.
name: robust_mesh
description: Detergent bottle, irregular grasp (Fig. 4a)
mu: 0.4
object:
  shape: mesh
  mesh_file: ../../../assets/objects/detergent_bottle.obj
  bullet_shape: convex_decomposition
  decomposition: {simplify_to_triangles: 10}
  weight_n: 2.923
hands:
  - name: right
    urdf: ../../../assets/hands/right_hand.urdf
    base_pose: {xyz: [0.07, -0.087, -0.01], quat_wxyz: [0, 0, 0.70710678118654752, 0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:                      # points in the bottle frame, projected onto its surface
        index:  {point: [-0.045, -0.040, -0.045]}
        middle: {point: [-0.05, -0.052, -0.010]}
        ring:   {point: [-0.045, -0.040, 0.030]}
        thumb:  {point: [0.05, -0.02, -0.13]}
  - name: left
    urdf: ../../../assets/hands/left_hand.urdf
    base_pose: {xyz: [0.07, 0.087, -0.035], quat_wxyz: [0, 0, 0.70710678118654752, -0.70710678118654752]}
    grasp:
      mode: contact_targets
      targets:
        index:  {point: [-0.045, 0.040, -0.085]}
        middle: {point: [-0.045, 0.038, -0.040]}
        ring:   {point: [-0.05, 0.052, 0.005]}
        thumb:  {point: [0.05, 0.025, -0.13]}
solve: {method: exact, cost: linf}
