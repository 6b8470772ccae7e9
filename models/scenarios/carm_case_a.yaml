# The paper's case study (Alatartsev et al. 2014, §4.2), case A: trapezoidal law.
# Fixed by the issue, not tuned: X-ray source on a circle of radius 0.75 m around the
# isocenter in the plane perpendicular to the patient axis (world x), 200° sweep from
# -100° to +100° (0° = source straight below the isocenter), 21 truncated cones every
# 10° (±0.02 m, 6°), approach axis through the isocenter, x_hint along the patient axis;
# trapezoidal law, 20 % acceleration, 11 nodes; max joint jerk at 250 Hz; 10 iterations.
#
# Placement: isocenter at (1.7, 0, 1.0) m in the robot's base frame (reachable as given).
# Duration: T = 10 s, not 6 s. Near -90° the wrist centre passes above the shoulder with
# the forearm almost parallel to the flange axis (|a5| = 0.076 rad at -90°), so axis 4
# turns by about 2.3 rad within 20° of the sweep, during the acceleration phase. At
# T = 6 s that needs 3.84 rad/s on axis 4 (limit 2.37 rad/s); 10 s is the smallest whole
# second within every velocity limit (axis 4 at 97 % of its limit).
# q_seed: the elbow-up, front-facing branch (axis 1 towards the table, axis 3 near
# horizontal); it is the only branch that reaches the whole sweep within the joint
# limits. The chained IK keeps it continuous from -100° to +100°.
# Acceleration limits (the model has none): plausible for a 210 kg-class arm.
name: carm_case_a
robot:
  model: package://drakerelax/robots/carm_robot.urdf
  base_frame: base_link
  tool_frame: xray_source
  q_seed: [0.131, -0.309, 0.247, -1.129, 0.145, 0.95]
  acceleration_limits: [2.5, 2.5, 2.5, 7.0, 7.0, 10.0]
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
optimizer: {method: rubber_band, iterations: 10, initial_step: 0.25}   # the paper's table
