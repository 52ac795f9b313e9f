name: fuzz_seed
mu: 0.4
gravity: [0, 0, -9.81]
object:
  shape: mesh
  mesh_file: ../assets/objects/detergent_bottle.obj
  mass_kg: 0.3
  pose: {xyz: [0, 0, 0], rpy_deg: [0, 0, 10]}
hands:
  - name: right
    urdf: ../assets/hands/right_hand.urdf
    base_pose: {xyz: [0.07, -0.087, -0.01], rpy: [1.5707963, 0, 3.14159265]}
    grasp:
      mode: auto_close
      fingers: [index, thumb]
      joint_positions: {right_index_joint_0: 0.1}
      close_directions: {index: {right_index_joint_1: 1, right_index_joint_2: 1}}
      auto_close: {step_rad: 0.01, max_travel_rad: 4.0, tolerance_m: 0.0001}
solve: {method: paper, cost: l2, soft_gamma_m: 0.01}
validate:
  mode: torque
  kp: 10
  kd: 0.005
  time_step_s: 0.001
  solver_iterations: 100
  settle_s: 0.2
  hold_s: 2.0
  directions: 6
  extra_wrench: [0, 0, 0, 0, 0, 0]
  ramp_steps: 2
  ramp_increment_kg: 0.1
  check_determinism: true
  thresholds: {max_translation_mm: 5, max_rotation_deg: 3, allow_contact_loss: false, allow_friction_violation: false}
expect: {verdict: pass, solver_status: optimal, max_translation_mm: 5, max_rotation_deg: 3, min_capacity: 1, max_friction_violations: 0}
