"""The rubber-band optimiser, checked against independent computations, never its own
report: forward kinematics of the result's via configurations, a cost recomputed from
the trajectory, a path with no freedom."""

import numpy as np
import pytest
from small_case import small_carm_yaml, strict_ur5e_yaml

import drakerelax as dr
from drakerelax.trajectory import build_trajectory


@pytest.fixture(scope="module")
def small():
    return dr.scenario_from_yaml(small_carm_yaml())


@pytest.fixture(scope="module")
def small_result(small):
    return dr.optimize(small, iterations=3)


def _plant_pose(robot, q):
    plant = robot.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    return plant.CalcRelativeTransform(context, plant.world_frame(), robot.tool_frame)


def test_never_worse_and_history_non_increasing(small_result):
    r = small_result
    assert r.cost <= r.initial_cost
    assert r.history[0] == r.initial_cost
    assert r.history[-1] == r.cost
    assert np.all(np.diff(r.history) <= 0)


def test_result_via_points_inside_their_volumes_by_fk(small, small_result):
    for volume, point in zip(small.volumes, small_result.via_points):
        X_WG = _plant_pose(small.robot, point.q)
        p = X_WG.translation()
        z = X_WG.rotation().matrix()[:, 2]
        r = np.linalg.norm(p - volume.apex)
        assert volume.radius - volume.distance_tolerance - 1e-5 <= r
        assert r <= volume.radius + volume.distance_tolerance + 1e-5
        tilt = np.arccos(np.clip(np.dot(p - volume.apex, volume.direction) / r, -1, 1))
        assert tilt <= volume.angle_tolerance + 1e-4
        gaze = np.arccos(np.clip(np.dot(z, (volume.apex - p) / r), -1, 1))
        assert gaze <= 1e-4
        assert volume.contains(X_WG)


def test_reported_cost_is_the_cost_of_the_returned_trajectory(small, small_result):
    r = small_result
    q_via = np.array([p.q for p in r.via_points])
    rebuilt = build_trajectory(small.robot, q_via, small.motion_law, small.sample_rate_hz)
    samples = rebuilt.sample(small.sample_rate_hz)
    assert np.max(np.abs(samples.qddd)) == pytest.approx(r.cost, rel=1e-9)
    # and the trajectory passes through the via configurations at their times
    q_at = r.trajectory.positions(r.trajectory.via_times)
    np.testing.assert_allclose(q_at, q_via, atol=1e-9)


def test_path_with_fixed_poses_only_keeps_its_cost():
    robot = dr.Robot("package://drakerelax/robots/ur5e.urdf", "tool0")
    text = strict_ur5e_yaml(robot, count=5, duration=3.0)
    scenario = dr.scenario_from_yaml(text)
    result = dr.optimize(scenario, iterations=3)
    assert result.cost == result.initial_cost
    assert result.history == [result.initial_cost] * len(result.history)
    for volume, point in zip(scenario.volumes, result.via_points):
        X = _plant_pose(robot, point.q)
        assert np.linalg.norm(X.translation() - volume.position) <= 1e-5


def test_callback_stop_iteration_returns_best_so_far(small):
    seen = []

    def callback(intermediate):
        seen.append(intermediate.cost)
        raise StopIteration

    result = dr.optimize(small, iterations=5, callback=callback)
    assert result.stopped_by == "callback"
    assert result.iterations == 1
    assert result.cost == seen[0] <= result.initial_cost


def test_time_budget_returns_best_so_far(small):
    result = dr.optimize(small, iterations=1000, time_budget_s=0.3)
    assert result.stopped_by == "time_budget"
    assert result.cost <= result.initial_cost
    q_via = np.array([p.q for p in result.via_points])
    rebuilt = build_trajectory(small.robot, q_via, small.motion_law, small.sample_rate_hz)
    assert np.max(np.abs(rebuilt.sample(250).qddd)) == pytest.approx(result.cost, rel=1e-9)


def test_keyboard_interrupt_keeps_best(small):
    calls = []

    def interrupt(intermediate):
        calls.append(1)
        raise KeyboardInterrupt

    result = dr.optimize(small, iterations=5, callback=interrupt)
    assert result.stopped_by == "interrupted"
    assert result.cost <= result.initial_cost


def test_motion_law_search_keeps_ends_and_lowers_cost(small):
    from drakerelax.evaluator import Evaluator

    evaluator = Evaluator(
        small.robot, small.volumes, small.motion_law, small.cost, small.sample_rate_hz, small.q_seed
    )
    base = evaluator.initial()
    best, history = dr.optimize_motion_law(evaluator, base, nodes=7, iterations=5)
    law = best.trajectory.motion_law
    assert history[0] >= history[-1]
    s = law.evaluate([0.0, law.duration])
    assert s[0, 0] == pytest.approx(0.0, abs=1e-12) and s[0, 1] == pytest.approx(1.0, abs=1e-12)
    assert abs(s[1, 0]) < 1e-12 and abs(s[1, 1]) < 1e-12
    t = np.linspace(0, law.duration, 5001)
    assert np.all(np.diff(law.evaluate(t)[0]) >= -1e-12)
    # the cost claimed is the cost of that law on the initial path
    samples = base.trajectory.with_motion_law(law).sample(small.sample_rate_hz)
    assert np.max(np.abs(samples.qddd)) == pytest.approx(history[-1], rel=1e-9)


def test_scenario_from_python_parts_with_a_custom_cost():
    from pydrake.math import RollPitchYaw

    robot = dr.Robot("package://drakerelax/robots/ur5e.urdf", "tool0")
    q0 = np.array([0.2, -1.3, 1.5, -1.8, -1.5, 0.1])
    X0 = robot.tool_pose(q0)
    rpy = np.degrees(RollPitchYaw(X0.rotation()).vector())
    volumes = [
        dr.PoseBall(X0.translation() + [0.0, 0.04 * k, 0.0], rpy, 0.003, 10, 180) for k in range(5)
    ]

    def peak_speed(samples):
        return float(np.max(np.abs(samples.qd)))

    scenario = dr.Scenario.from_parts(
        robot, q0, volumes, dr.MinimumJerk(2.0), name="seam", cost=peak_speed
    )
    result = dr.optimize(scenario, iterations=2)
    assert result.cost_name == "peak_speed"
    q_via = np.array([p.q for p in result.via_points])
    rebuilt = build_trajectory(robot, q_via, scenario.motion_law, scenario.sample_rate_hz)
    assert peak_speed(rebuilt.sample(250)) == pytest.approx(result.cost, rel=1e-12)
    assert result.cost <= result.initial_cost
    with pytest.raises(dr.ScenarioError, match="q_seed"):
        dr.Scenario.from_parts(robot, q0[:3], volumes, dr.MinimumJerk(2.0))
