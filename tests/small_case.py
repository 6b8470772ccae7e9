"""A small C-arm case for end-to-end tests: 7 cones from -30° to +30°, T = 4 s."""

SMALL_CARM_YAML = """
name: small_carm
robot:
  model: {model}
  base_frame: base_link
  tool_frame: xray_source
  q_seed: [-0.454, -0.198, 0.327, -1.314, -0.471, 1.983]
  acceleration_limits: [2.5, 2.5, 2.5, 7.0, 7.0, 10.0]
path:
  - cone_arc:
      isocenter: [1.7, 0.0, 1.0]
      radius: 0.75
      start_deg: -30
      stop_deg: 30
      step_deg: 10
      distance_tolerance: 0.02
      angle_tolerance_deg: 6
motion_law:
  trapezoidal: {{duration: {duration}, accel_fraction: 0.2, nodes: 11}}
cost: max_joint_jerk
sample_rate_hz: 250
optimizer: {{iterations: 2, initial_step: 0.25}}
"""


def small_carm_yaml(model="package://drakerelax/robots/carm_robot.urdf", duration=4.0):
    return SMALL_CARM_YAML.format(model=model, duration=duration)
