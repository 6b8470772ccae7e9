"""The base placement search on a case whose ranking is known in closed form: a
Cartesian gantry (prismatic x, y, z, then a revolute tool axis) whose tool follows a
straight world-x line of three nearly fixed poses. With the base yawed by ψ, joint x
moves L cos ψ and joint y L sin ψ (joint r holds the tool's yaw still), so under one
law shape

* the max joint jerk is ∝ max(cos ψ, sin ψ): on ψ ∈ [20°, 40°] the best corner is 40°;
* the shortest feasible duration (velocity limits 1 and 0.2 m/s, accelerations far
  away) is ∝ max(cos ψ / 1, sin ψ / 0.2): the best corner is 20°.
"""

import math

import numpy as np
import pytest

import drakerelax as dr
from drakerelax.cli import main
from drakerelax.errors import ScenarioError
from drakerelax.search.placement import place, region_samples, round_up_duration

_INERTIAL = (
    '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" '
    'ixy="0" ixz="0" iyz="0"/></inertial>'
)
GANTRY_URDF = f"""<?xml version="1.0"?>
<robot name="gantry">
  <link name="base_link"/>
  <link name="l1">{_INERTIAL}</link><link name="l2">{_INERTIAL}</link>
  <link name="l3">{_INERTIAL}</link><link name="tool">{_INERTIAL}</link>
  <joint name="jx" type="prismatic"><parent link="base_link"/><child link="l1"/>
    <axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="1.0" effort="100"/></joint>
  <joint name="jy" type="prismatic"><parent link="l1"/><child link="l2"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="0.2" effort="100"/></joint>
  <joint name="jz" type="prismatic"><parent link="l2"/><child link="l3"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="1.0" effort="100"/></joint>
  <joint name="jr" type="revolute"><parent link="l3"/><child link="tool"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1.0" effort="100"/></joint>
</robot>
"""
_BALL = "radius: 0.0001, axis_tolerance_deg: 0.1, roll_tolerance_deg: 180"
GANTRY_YAML = f"""
name: gantry
robot:
  model: gantry.urdf
  tool_frame: tool
  q_seed: [0.2, 0.0, 0.5, 0.0]
  acceleration_limits: [100, 100, 100, 100]
  base_region: {{position_min: [0, 0, 0], position_max: [0, 0, 0], yaw_deg: [20, 40]}}
path:
  - pose_ball: {{position: [0.2, 0, 0.5], rpy_deg: [0, 0, 0], {_BALL}}}
  - pose_ball: {{position: [0.5, 0, 0.5], rpy_deg: [0, 0, 0], {_BALL}}}
  - pose_ball: {{position: [0.8, 0, 0.5], rpy_deg: [0, 0, 0], {_BALL}}}
motion_law:
  trapezoidal: {{duration: 2.0, accel_fraction: 0.2, nodes: 11}}
sample_rate_hz: 100
optimizer: {{method: minimax, minimax: {{max_evaluations: 20}}}}
placement: {{samples: 3, objective: min_duration, seed: 0, max_evaluations: 20,
            refine_rounds: 1}}
"""


@pytest.fixture(scope="module")
def gantry_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gantry")
    (folder / "gantry.urdf").write_text(GANTRY_URDF)
    (folder / "gantry.yaml").write_text(GANTRY_YAML)
    return folder / "gantry.yaml"


def _duration_form(yaw_deg):
    psi = math.radians(yaw_deg)
    return max(math.cos(psi) / 1.0, math.sin(psi) / 0.2)


def _cost_form(yaw_deg):
    psi = math.radians(yaw_deg)
    return max(math.cos(psi), math.sin(psi))


def test_min_duration_finds_the_corner_the_closed_form_ranks_first(gantry_file, tmp_path):
    code = main(["optimize", str(gantry_file), "--out", str(tmp_path), "--quiet"])
    assert code == 0
    found = place(dr.load_scenario(gantry_file))
    assert found.best.yaw_deg == pytest.approx(20.0, abs=1e-9)
    # Every pose tried follows the closed form (one constant), so the ranking is its.
    ratios = [p.shortest_duration_s / _duration_form(p.yaw_deg) for p in found.placements]
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-4)
    assert min(found.placements, key=lambda p: _duration_form(p.yaw_deg)) is found.best
    # The law's duration: the shortest feasible one, rounded up to 0.1 s, and feasible.
    assert found.duration_s == round_up_duration(found.best.shortest_duration_s)
    assert found.result.feasible and found.result.duration_s == found.duration_s
    # The files: placement.csv and best/ (a plain scenario that re-loads, base filled in).
    lines = (tmp_path / "placement.csv").read_text().splitlines()
    assert len(lines) == 1 + len(found.placements)
    best = dr.load_scenario(tmp_path / "best" / "scenario.yaml")
    assert best.placement is None and best.base_region is None
    assert best.spec.robot.base_rpy_deg[2] == pytest.approx(20.0)
    assert best.motion_law.duration == pytest.approx(found.duration_s)
    for name in ("summary.json", "trajectory.csv", "via_points.json"):
        assert (tmp_path / "best" / name).is_file()


def test_cost_objective_on_a_local_cluster_finds_the_other_corner(gantry_file):
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster:
        # T = 4 s: every yaw of the region is feasible (at 2 s, beyond 31° is not).
        text = gantry_file.read_text().replace("duration: 2.0", "duration: 4.0")
        scenario = dr.scenario_from_yaml(text, gantry_file.parent)
        found = place(scenario, objective="cost", executor=cluster)
    assert all(p.feasible for p in found.placements)
    assert found.best.yaw_deg == pytest.approx(40.0, abs=1e-9)
    ratios = [p.cost / _cost_form(p.yaw_deg) for p in found.placements]
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-3)
    assert found.duration_s == 4.0  # objective cost keeps the law's duration


def test_samples_are_seeded_and_stay_in_the_region():
    low, high = np.array([-0.5, -0.5, 0.0]), np.array([0.5, 0.5, 0.0])
    a = region_samples(low, high, [-30, 30], 7, 3)
    np.testing.assert_array_equal(a, region_samples(low, high, [-30, 30], 7, 3))
    assert np.all(a[:, :3] >= low) and np.all(a[:, :3] <= high)
    assert np.all(np.abs(a[:, 3]) <= 30) and np.all(a[:, 2] == 0.0)
    assert not np.array_equal(a, region_samples(low, high, [-30, 30], 7, 4))


def test_round_up_duration():
    assert round_up_duration(2.5684) == 2.6
    assert round_up_duration(2.6) == 2.6
    assert round_up_duration(2.6000000001) == 2.6  # float slack
    assert round_up_duration(2.61) == 2.7


@pytest.mark.parametrize(
    "edit, message",
    [
        ("yaw_deg: [20, 40]", "yaw_deg: [40, 20]"),
        ("position_max: [0, 0, 0]", "position_max: [-1, 0, 0]"),
        ("objective: min_duration", "objective: fastest"),
        ("samples: 3", "samples: 0"),
    ],
)
def test_bad_placement_settings_are_one_line_errors(gantry_file, edit, message):
    text = gantry_file.read_text().replace(edit, message)
    with pytest.raises(ScenarioError) as error:
        dr.scenario_from_yaml(text, gantry_file.parent)
    assert "\n" not in str(error.value)
    assert str(error.value).startswith(("robot.base_region", "placement."))


def test_placement_needs_a_region(gantry_file):
    text = gantry_file.read_text().replace(
        "  base_region: {position_min: [0, 0, 0], position_max: [0, 0, 0], yaw_deg: [20, 40]}\n",
        "",
    )
    with pytest.raises(ScenarioError, match="placement: needs robot.base_region"):
        dr.scenario_from_yaml(text, gantry_file.parent)
