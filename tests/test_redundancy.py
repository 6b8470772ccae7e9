"""Redundant arms: ``robot.redundancy`` makes one joint's value at each via-point a search
coordinate, and IK solves the rest.

Two 7-joint fixtures (tests/redundant_arms.py) from the bundled C-arm robot's
kinematics: one with a tilting stand under the six-axis arm (the other six form an OPW
arm with the tilt locked: closed form), one with an extra yaw joint in the forearm
(between the six: Drake IK with the joint pinned). Each is run against the same task
with the joint pinned
(tolerance 0): the same initial path, a result no worse, every via-point inside its
volume by Drake's forward kinematics of the saved q, and the joint where its coordinate
says, within its band around the seed chain.
"""

import math

import numpy as np
import pytest
from redundant_arms import redundant_scenario
from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.errors import ScenarioError
from drakerelax.search.parameter_sets import StepSpace


def _check_via_points(scenario, result, joint, tolerance_deg):
    robot = scenario.robot
    j = robot.joint_names.index(joint)
    for volume, point in zip(scenario.volumes, result.via_points):
        q = np.asarray(point.q)
        X_WG = robot.tool_pose(q)  # the plant's own forward kinematics
        assert volume.volume.contains(X_WG), volume.volume.why_outside(X_WG)
        assert q[j] == pytest.approx(volume.centre + point.u[-1], abs=1e-9)
        assert abs(q[j] - volume.centre) <= math.radians(tolerance_deg) + 1e-9
        assert robot.within_position_limits(q, tol=1e-9)


@pytest.fixture(scope="module")
def stand_runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("stand")
    pinned = redundant_scenario(tmp, "stand", "tilt", 0, "stand")
    free = redundant_scenario(tmp, "stand", "tilt", 8, "stand")
    runs = {}
    for name, scenario in (("pinned", pinned), ("free", free)):
        runs[name] = dr.optimize(scenario, "minimax", max_evaluations=300)
        runs[f"{name}_rubber_band"] = dr.optimize(scenario, "rubber_band", iterations=2)
    return pinned, free, runs


def test_locked_first_joint_closed_form_no_worse_than_pinned(stand_runs):
    pinned, free, runs = stand_runs
    assert free.robot.locked_ik(free.robot.joint_names.index("tilt")) is not None
    assert "closed form" in free.redundancy_note
    assert runs["free"].initial_cost == runs["pinned"].initial_cost  # one seed chain
    assert runs["free"].cost <= runs["pinned"].cost * (1 + 1e-12)
    assert runs["free"].cost < runs["free"].initial_cost
    # The rubber band sees the coordinate too (its steps may not pay: no worse, then).
    assert runs["free_rubber_band"].cost <= runs["pinned_rubber_band"].cost * (1 + 1e-12)
    _check_via_points(free, runs["free_rubber_band"], "tilt", 8)
    _check_via_points(free, runs["free"], "tilt", 8)
    _check_via_points(pinned, runs["pinned"], "tilt", 0)
    offsets = [abs(p.u[-1]) for p in runs["free"].via_points]
    assert max(offsets) > 1e-6  # the joint was moved: the search used the coordinate
    assert any("tilt searched" in note for note in runs["free"].notes)


def test_closed_form_with_the_joint_locked_is_exact(stand_runs):
    """The locked closed form puts the tool at the target pose to round-off (Drake FK)."""
    _, free, runs = stand_runs
    robot = free.robot
    for volume, point in zip(free.volumes, runs["free"].via_points):
        X_target, X_WG = volume.pose(point.u), robot.tool_pose(point.q)
        assert np.allclose(X_WG.GetAsMatrix4(), X_target.GetAsMatrix4(), atol=1e-9)


def test_both_methods_see_the_coordinate(stand_runs):
    pinned, free, _ = stand_runs
    assert StepSpace(free.volumes).n_path == StepSpace(pinned.volumes).n_path + len(free.volumes)


def test_middle_joint_drake_ik_no_worse_than_pinned(tmp_path):
    pinned = redundant_scenario(tmp_path, "yaw", "yaw", 0, "base_link", cones=4)
    free = redundant_scenario(tmp_path, "yaw", "yaw", 5, "base_link", cones=4)
    assert "Drake's IK with it pinned" in free.redundancy_note
    assert "lies between them" in free.redundancy_note
    for method, settings in (
        ("rubber_band", {"iterations": 1}),
        ("minimax", {"max_evaluations": 120}),
    ):
        a = dr.optimize(pinned, method, **settings)
        b = dr.optimize(free, method, **settings)
        assert b.initial_cost == pytest.approx(a.initial_cost, rel=1e-6)
        assert b.cost <= a.cost * (1 + 1e-6)
        _check_via_points(free, b, "yaw", 5)
        _check_via_points(pinned, a, "yaw", 0)
    assert max(abs(p.u[-1]) for p in b.via_points) > 1e-6  # minimax moved the joint


def test_bad_redundancy_is_one_line(tmp_path):
    with pytest.raises(ScenarioError, match=r"^robot\.redundancy\.joint: unknown joint 'elbow'"):
        redundant_scenario(tmp_path, "stand", "elbow", 5, "stand")
    with pytest.raises(ScenarioError, match=r"^robot\.redundancy: the model has 6 joints"):
        dr.scenario_from_yaml(
            small_carm_yaml().replace(
                "robot:\n", "robot:\n  redundancy: {joint: joint_a1, tolerance_deg: 5}\n"
            )
        )


def test_check_result_rederives_the_band(stand_runs, tmp_path):
    """The free result passes the check of its own scenario, and fails that of the pinned
    one (same volumes and seed chain, a band of zero) at the via-points it moved."""
    pinned, free, runs = stand_runs
    runs["free"].save(tmp_path)
    assert dr.testing.check_result(free, tmp_path).ok
    report = dr.testing.check_result(pinned, tmp_path)
    moved = [p.index for p in runs["free"].via_points if abs(p.u[-1]) > 1e-9]
    flagged = [v.index for v in report.via_points if "beyond its band" in v.why]
    assert flagged == moved and moved
