"""Scenario files: each bad input names its key; the cone_arc shorthand expands to the
case-A circle (checked with independent trigonometry) and round-trips through YAML."""

import math
import re
import textwrap

import numpy as np
import pytest

import drakerelax as dr
from drakerelax.scenario import dump_spec, load_spec

BASE = textwrap.dedent("""\
    name: test
    robot:
      model: package://drakerelax/robots/carm_robot.urdf
      base_frame: base_link
      tool_frame: xray_source
      q_seed: [0.131, -0.309, 0.247, -1.129, 0.145, 0.95]
      acceleration_limits: [2.5, 2.5, 2.5, 7.0, 7.0, 10.0]
    path:
      - truncated_cone: {apex: [1.7, 0, 1.0], nominal: [1.7, 0, 0.25],
                         distance_tolerance: 0.02, angle_tolerance_deg: 6}
      - truncated_cone: {apex: [1.7, 0, 1.0], nominal: [1.7, 0.75, 1.0],
                         distance_tolerance: 0.02, angle_tolerance_deg: 6}
    motion_law:
      trapezoidal: {duration: 10.0, accel_fraction: 0.2, nodes: 11}
    cost: max_joint_jerk
    sample_rate_hz: 250
    """)


def edited(old, new):
    assert old in BASE
    return BASE.replace(old, new)


def test_base_text_loads(tmp_path):
    scenario = dr.scenario_from_yaml(BASE, tmp_path)
    assert len(scenario.volumes) == 2 and scenario.sample_rate_hz == 250
    np.testing.assert_allclose(scenario.volumes[0].nominal_pose.translation(), [1.7, 0, 0.25])


BAD = {
    "unknown_key": (("  model: package", "  modle: package"), [r"robot\.modle", "unknown key"]),
    "wrong_type": (("sample_rate_hz: 250", "sample_rate_hz: fast"), ["sample_rate_hz"]),
    "q_seed_length": (
        (
            "q_seed: [0.131, -0.309, 0.247, -1.129, 0.145, 0.95]",
            "q_seed: [0.131, -0.309, 0.247, -1.129, 0.145]",
        ),
        ["q_seed", "expected 6 values"],
    ),
    "acceleration_limits_length": (
        ("[2.5, 2.5, 2.5, 7.0, 7.0, 10.0]", "[2.5, 2.5, 2.5, 7.0, 7.0, 10.0, 1.0]"),
        ["acceleration_limits", "expected 6 values"],
    ),
    "tool_frame": (
        ("tool_frame: xray_source", "tool_frame: xray_sauce"),
        ["tool_frame", "unknown frame", "xray_sauce"],
    ),
    "distance_tolerance": (
        (
            "distance_tolerance: 0.02, angle_tolerance_deg: 6}\n  - ",
            "distance_tolerance: 0, angle_tolerance_deg: 6}\n  - ",
        ),
        [r"path\[0\]", "distance_tolerance"],
    ),
    "negative_distance_tolerance": (
        (
            "nominal: [1.7, 0.75, 1.0],\n                     distance_tolerance: 0.02",
            "nominal: [1.7, 0.75, 1.0],\n                     distance_tolerance: -0.02",
        ),
        [r"path\[1\]", "distance_tolerance"],
    ),
    "duration": (("duration: 10.0", "duration: 0.0"), ["duration"]),
    "negative_duration": (("duration: 10.0", "duration: -3"), ["duration"]),
    "unknown_law_key": (
        ("accel_fraction: 0.2", "accel_fractoin: 0.2"),
        [r"motion_law\.trapezoidal\.accel_fractoin"],
    ),
    "path_wrong_type": (
        (
            "apex: [1.7, 0, 1.0], nominal: [1.7, 0, 0.25]",
            "apex: [1.7, zero, 1.0], nominal: [1.7, 0, 0.25]",
        ),
        [r"path\[0\]\.truncated_cone\.apex"],
    ),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_input_names_the_key(case, tmp_path):
    (old, new), patterns = BAD[case]
    with pytest.raises(dr.ScenarioError, match=patterns[0]) as info:
        dr.scenario_from_yaml(edited(old, new), tmp_path)
    message = str(info.value)
    assert "\n" not in message
    for pattern in patterns[1:]:
        assert re.search(pattern, message), (pattern, message)


def test_missing_model_file(tmp_path):
    path = tmp_path / "scenario.yaml"
    path.write_text(
        edited(
            "model: package://drakerelax/robots/carm_robot.urdf", "model: robots/no_such_robot.urdf"
        )
    )
    with pytest.raises(dr.ScenarioError, match="not found") as info:
        dr.load_scenario(path)
    assert "no_such_robot.urdf" in str(info.value)
    assert str(tmp_path) in str(info.value)  # relative to the scenario file's folder


def test_relative_model_path_is_relative_to_the_scenario(tmp_path):
    from drakerelax.robot import models_dir

    (tmp_path / "robots").mkdir()
    urdf = (models_dir() / "robots" / "carm_robot.urdf").read_text()
    (tmp_path / "robots" / "copy.urdf").write_text(urdf)
    path = tmp_path / "scenario.yaml"
    path.write_text(
        edited("model: package://drakerelax/robots/carm_robot.urdf", "model: robots/copy.urdf")
    )
    assert dr.load_scenario(path).robot.num_positions == 6


def test_missing_scenario_file(tmp_path):
    with pytest.raises(dr.ScenarioError, match="not found"):
        dr.load_scenario(tmp_path / "nothing.yaml")


# ------------------------------------------------------------------------- cone_arc


def test_cone_arc_expands_to_the_case_a_circle():
    spec = load_spec(dr.bundled_scenario("carm_case_a"))
    assert len(spec.path) == 1 and spec.path[0].cone_arc is not None
    expanded = dr.expand(spec)
    assert len(expanded.path) == 21
    center = np.array([1.7, 0.0, 1.0])
    for k, entry in enumerate(expanded.path):
        cone = entry.truncated_cone
        assert cone is not None and entry.cone_arc is None
        nominal = np.asarray(cone.nominal, float)
        np.testing.assert_allclose(cone.apex, center, atol=1e-15)
        assert cone.distance_tolerance == 0.02 and cone.angle_tolerance_deg == 6
        offset = nominal - center
        assert offset[0] == pytest.approx(0.0, abs=1e-12)  # the plane x = 1.7
        assert np.linalg.norm(offset) == pytest.approx(0.75, abs=1e-12)
        # Angle from "straight below" (−z), positive right-handed about +x (towards +y).
        angle = math.degrees(math.atan2(offset[1], -offset[2]))
        assert angle == pytest.approx(-100 + 10 * k, abs=1e-9)
        theta = math.radians(-100 + 10 * k)
        np.testing.assert_allclose(
            nominal, center + 0.75 * np.array([0, math.sin(theta), -math.cos(theta)]), atol=1e-12
        )


def test_expanded_spec_round_trips(case_a):
    expanded = dr.expand(case_a.spec)
    text = dump_spec(expanded)
    assert "cone_arc" not in text
    reloaded = dr.scenario_from_yaml(text)
    assert len(reloaded.volumes) == len(case_a.volumes) == 21
    for a, b in zip(case_a.volumes, reloaded.volumes):
        X_a, X_b = a.nominal_pose, b.nominal_pose
        np.testing.assert_allclose(X_b.translation(), X_a.translation(), atol=1e-12)
        np.testing.assert_allclose(X_b.rotation().matrix(), X_a.rotation().matrix(), atol=1e-12)
    # The explicit list also round-trips: dumping it again is a fixed point.
    assert dump_spec(dr.expand(reloaded.spec)) == text
