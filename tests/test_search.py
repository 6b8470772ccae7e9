"""Every search method, checked against independent computations, never its own report:
forward kinematics of the result's via configurations against the volumes as the
scenario defines them, a cost recomputed from the trajectory, a path with no freedom,
and the stops (callback, time budget, Ctrl-C) that must keep the best path so far."""

import numpy as np
import pytest
from small_case import fixed_positions, strict_ur5e_yaml

import drakerelax as dr
from drakerelax.trajectory import build_trajectory

#: Every method, with settings small enough for a test.
METHODS = {
    "rubber_band": {"iterations": 3},
    "minimax": {"max_evaluations": 300},
    "global": {"strategy": "restarts", "restarts": 1, "max_evaluations": 400},
}

#: The small case's arc (tests/small_case.py), as the scenario file defines it.
ISOCENTER = np.array([1.7, 0.0, 1.0])
RADIUS, DISTANCE_TOL, ANGLE_TOL = 0.75, 0.02, np.radians(6.0)
ANGLES = np.radians(np.arange(-30, 31, 10))


@pytest.fixture(scope="module", params=list(METHODS))
def small_result(request, small):
    return dr.optimize(small, request.param, **METHODS[request.param])


def test_every_method_is_registered():
    assert set(dr.METHODS) == set(METHODS)


def _plant_pose(robot, q):
    plant = robot.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    return plant.CalcRelativeTransform(context, plant.world_frame(), robot.tool_frame)


def test_never_worse_and_history_non_increasing(small_result):
    r = small_result
    assert r.method in METHODS
    assert r.cost < r.initial_cost  # every method finds some gain on this arc
    assert r.history[0] == r.initial_cost
    assert r.history[-1] == r.cost
    assert np.all(np.diff(r.history) <= 0)


def test_result_via_points_inside_their_volumes_by_fk(small, small_result):
    """Each cone re-derived from the arc's definition: nominal point on the circle at its
    angle (0 straight below the isocenter, turning about +x), approach axis on the
    isocenter, distance and angle within the tolerances."""
    for angle, point in zip(ANGLES, small_result.via_points):
        nominal = ISOCENTER + RADIUS * np.array([0.0, np.sin(angle), -np.cos(angle)])
        X_WG = _plant_pose(small.robot, point.q)
        p = X_WG.translation()
        z = X_WG.rotation().matrix()[:, 2]
        r = np.linalg.norm(p - ISOCENTER)
        assert RADIUS - DISTANCE_TOL - 1e-5 <= r <= RADIUS + DISTANCE_TOL + 1e-5
        cos_tilt = np.dot(p - ISOCENTER, nominal - ISOCENTER) / (r * RADIUS)
        assert np.arccos(np.clip(cos_tilt, -1, 1)) <= ANGLE_TOL + 1e-4
        gaze = np.arccos(np.clip(np.dot(z, (ISOCENTER - p) / r), -1, 1))
        assert gaze <= 1e-4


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
    for method, settings in METHODS.items():
        result = dr.optimize(scenario, method, **settings)
        assert result.cost == result.initial_cost, method
        assert result.history == [result.initial_cost] * len(result.history)
    for position, point in zip(fixed_positions(text), result.via_points):
        X = _plant_pose(robot, point.q)
        assert np.linalg.norm(X.translation() - position) <= 1e-5


@pytest.mark.parametrize("method", list(METHODS))
def test_callback_stop_iteration_returns_best_so_far(small, method):
    seen = []

    def callback(intermediate):
        seen.append(intermediate.cost)
        raise StopIteration

    result = dr.optimize(small, method, callback=callback)
    assert result.stopped_by == "callback"
    assert result.iterations == 1
    assert result.cost == seen[0] <= result.initial_cost


@pytest.mark.parametrize("method", list(METHODS))
def test_time_budget_returns_best_so_far(small, method):
    endless = {"iterations": 100_000} if method == "rubber_band" else {}
    result = dr.optimize(small, method, time_budget_s=0.3, **endless)
    assert result.stopped_by == "time_budget"
    assert result.cost <= result.initial_cost
    q_via = np.array([p.q for p in result.via_points])
    rebuilt = build_trajectory(small.robot, q_via, small.motion_law, small.sample_rate_hz)
    assert np.max(np.abs(rebuilt.sample(250).qddd)) == pytest.approx(result.cost, rel=1e-9)


@pytest.mark.parametrize("method", list(METHODS))
def test_keyboard_interrupt_keeps_best(small, method):
    calls = []

    def interrupt(intermediate):
        calls.append(1)
        raise KeyboardInterrupt

    result = dr.optimize(small, method, callback=interrupt)
    assert result.stopped_by == "interrupted"
    assert result.cost <= result.initial_cost


def test_motion_law_search_keeps_ends_and_lowers_cost(small):
    from drakerelax.evaluation.evaluator import Evaluator

    evaluator = Evaluator.of(small)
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
    result = dr.optimize(scenario, "minimax", max_evaluations=200)
    assert result.cost_name == "peak_speed"
    assert any("not a maximum" in note for note in result.notes)
    q_via = np.array([p.q for p in result.via_points])
    rebuilt = build_trajectory(robot, q_via, scenario.motion_law, scenario.sample_rate_hz)
    assert peak_speed(rebuilt.sample(250)) == pytest.approx(result.cost, rel=1e-12)
    assert result.cost <= result.initial_cost
    with pytest.raises(dr.ScenarioError, match="q_seed"):
        dr.Scenario.from_parts(robot, q0[:3], volumes, dr.MinimumJerk(2.0))


def test_unknown_method_or_setting_is_a_clear_error(small):
    with pytest.raises(dr.DrakeRelaxError, match=r"unknown method 'simplex' \(known: "):
        dr.optimize(small, "simplex")
    with pytest.raises(dr.DrakeRelaxError, match=r"unknown setting 'max_evals' for method"):
        dr.optimize(small, "minimax", max_evals=10)
