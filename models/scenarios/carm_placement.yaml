# Case A with the robot's base free: where should it stand so that the C-arm sweep runs
# fastest? The sweep, the cones, the law's shape and the limits are case A's
# (carm_case_a.yaml); the isocenter stays at (1.7, 0, 1.0) m in the world, and the base
# may move in a 1 m × 1 m floor area around case A's placement (the world origin), with
# ±30° of yaw. At case A's placement the nominal path needs T ≥ 10 s (the wrist passes
# near its singularity); the search looks for the pose whose optimised path allows the
# shortest duration under the same law shape (objective min_duration; T × the speed-
# envelope margin, rounded up to 0.1 s).
# Each pose's inner search is minimax with 300 evaluations (≈ 3 s); the chosen scenario
# (DIR/best/scenario.yaml) is optimised once more with the same settings.
name: carm_placement
robot:
  model: package://drakerelax/robots/carm_robot.urdf
  base_frame: base_link
  tool_frame: xray_source
  q_seed: [0.131, -0.309, 0.247, -1.129, 0.145, 0.95]
  acceleration_limits: [2.5, 2.5, 2.5, 7.0, 7.0, 10.0]
  base_region:
    position_min: [-0.5, -0.5, 0.0]
    position_max: [0.5, 0.5, 0.0]
    yaw_deg: [-30, 30]
path:
  - cone_arc:
      isocenter: [1.7, 0.0, 1.0]
      radius: 0.75
      axis: [1.0, 0.0, 0.0]
      zero_direction: [0.0, 0.0, -1.0]
      start_deg: -100
      stop_deg: 100
      step_deg: 10
      distance_tolerance: 0.02
      angle_tolerance_deg: 6
      x_hint: [1.0, 0.0, 0.0]
motion_law:
  trapezoidal: {duration: 10.0, accel_fraction: 0.2, nodes: 11}
cost: max_joint_jerk
sample_rate_hz: 250
optimizer:
  method: minimax
  minimax: {max_evaluations: 300}
placement:
  samples: 16
  objective: min_duration
  seed: 0
  max_evaluations: 300
  refine_rounds: 3
