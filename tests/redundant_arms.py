"""Two 7-joint fixtures written from the bundled C-arm robot's kinematics, and the small
C-arm task on them with ``robot.redundancy`` (tests/test_redundancy.py,
tests/test_redundancy_jacobian.py, benchmarks/bench_redundancy_jacobian.py):

- ``stand``: a tilting stand under the six-axis arm (joint ``tilt``, first in the chain:
  the other six form an OPW arm with it locked, closed form);
- ``yaw``: an extra yaw joint in the forearm (joint ``yaw``, between the six: Drake IK
  with it pinned).
"""

from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.robot import models_dir

CARM_Q_SEED = [-0.454, -0.198, 0.327, -1.314, -0.471, 1.983]


def tilting_stand(text):
    stand = """
  <link name="stand"/>
  <joint name="tilt" type="revolute">
    <parent link="stand"/><child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.4" upper="0.4" velocity="1.0" effort="1000"/>
  </joint>
"""
    return text.replace('<link name="base_link">', stand + '  <link name="base_link">', 1)


def forearm_yaw(text):
    old = """    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.5 0 0.041" rpy="0 0 0"/>"""
    assert old in text
    yaw = """  <link name="link_3b"/>
  <joint name="yaw" type="revolute">
    <parent link="link_3"/><child link="link_3b"/>
    <origin xyz="0.25 0 0.041" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.4" upper="0.4" velocity="1.0" effort="1000"/>
  </joint>
"""
    new = """    <parent link="link_3b"/>
    <child link="link_4"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>"""
    return text.replace(old, new).replace(
        '  <joint name="joint_a4"', yaw + '  <joint name="joint_a4"'
    )


def redundant_scenario(tmp_path, kind, joint, tolerance_deg, base_frame, cones=None):
    """The small C-arm task on fixture ``kind`` ("stand" or "yaw", its URDF written into
    ``tmp_path``) with ``joint`` searched within ±``tolerance_deg`` (0: pinned); ``cones``
    shortens the path."""
    source = (models_dir() / "robots" / "carm_robot.urdf").read_text()
    path = tmp_path / f"{kind}.urdf"
    path.write_text((tilting_stand if kind == "stand" else forearm_yaw)(source))
    robot = dr.Robot(path, "xray_source", base_frame=base_frame)
    extra = "tilt" if kind == "stand" else "yaw"
    seed = dict(zip([f"joint_a{k}" for k in range(1, 7)], CARM_Q_SEED), **{extra: 0.0})
    q_seed = [seed[name] for name in robot.joint_names]
    text = small_carm_yaml(model=str(path)).replace(
        "base_frame: base_link", f"base_frame: {base_frame}"
    )
    text = text.replace(f"q_seed: [{', '.join(map(str, CARM_Q_SEED))}]", f"q_seed: {q_seed}")
    text = text.replace("acceleration_limits: [2.5, 2.5, 2.5, 7.0, 7.0, 10.0]", "")
    if tolerance_deg is not None:  # (None: the bare 7-joint arm, no joint held)
        text = text.replace(
            "robot:\n",
            f"robot:\n  redundancy: {{joint: {joint}, tolerance_deg: {tolerance_deg}}}\n",
        )
    if cones is not None:
        text = text.replace("stop_deg: 30", f"stop_deg: {-30 + 10 * (cones - 1)}")
    return dr.scenario_from_yaml(text, base_dir=tmp_path)
