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


def strict_ur5e_yaml(robot, count, duration):
    """A strict path on the UR5e: ``count`` fixed poses taken by forward kinematics
    along a straight joint-space line (so each is reachable), minimum-jerk law."""
    import numpy as np
    from pydrake.math import RollPitchYaw

    q_a = np.array([0.2, -1.3, 1.5, -1.8, -1.5, 0.1])
    q_b = np.array([0.8, -1.0, 1.1, -1.7, -1.4, 0.5])
    entries = []
    for s in np.linspace(0, 1, count):
        X = robot.tool_pose((1 - s) * q_a + s * q_b)
        rpy = np.degrees(RollPitchYaw(X.rotation()).vector())
        entries.append(
            "  - fixed_pose: {position: [%s], rpy_deg: [%s]}"
            % (
                ", ".join(repr(float(v)) for v in X.translation()),
                ", ".join(repr(float(v)) for v in rpy),
            )
        )
    return f"""
name: strict
robot: {{model: package://drakerelax/robots/ur5e.urdf, tool_frame: tool0,
        q_seed: {[float(v) for v in q_a]}, acceleration_limits: [10, 10, 10, 10, 10, 10]}}
path:
{chr(10).join(entries)}
motion_law: {{minimum_jerk: {{duration: {duration}}}}}
"""


def fixed_positions(text):
    """The positions of the ``fixed_pose`` entries of a scenario's YAML text, read from
    the text itself (not from the volumes built from it)."""
    from pydrake.common.yaml import yaml_load

    return [entry["fixed_pose"]["position"] for entry in yaml_load(data=text)["path"]]


def third_difference_jerk(trajectory, rate, margin_s=0.1):
    """Max |q⃛| from third differences of positions sampled from ``trajectory`` at
    ``rate``, the difference at samples k..k+3 standing for the jerk at their midpoint;
    midpoints within ``margin_s`` of the ends left out (0: none)."""
    import numpy as np

    t = np.arange(0.0, trajectory.duration + 1e-12, 1.0 / rate)
    jerk = np.diff(trajectory.positions(t), 3, axis=0) * rate**3
    mid = t[:-3] + 1.5 / rate
    keep = (mid > margin_s) & (mid < trajectory.duration - margin_s)
    return float(np.abs(jerk[keep]).max())


def run_cli(*args, cwd=None):
    """``python -m drakerelax ARGS`` as a subprocess; its CompletedProcess."""
    import subprocess
    import sys

    return subprocess.run(
        [sys.executable, "-m", "drakerelax", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


#: A one-joint arm (the joint's axis z): a sphere of radius POINTER_TIP at POINTER_ARM from
#: the axis, the tool at its centre (clearance tests with a closed form).
POINTER_ARM, POINTER_TIP = 0.8, 0.1
POINTER_URDF = f"""<?xml version="1.0"?>
<robot name="pointer">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="1"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="tip"><origin xyz="{POINTER_ARM} 0 0"/>
      <geometry><sphere radius="{POINTER_TIP}"/></geometry></collision>
  </link>
  <link name="tool"/>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-4" upper="4" velocity="3" effort="1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="arm"/><child link="tool"/><origin xyz="{POINTER_ARM} 0 0"/>
  </joint>
</robot>
"""
