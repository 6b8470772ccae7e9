"""The jerk-limited ``s_curve`` law (ruckig): continuity, limits, boundaries, the
impossible-T error, and its use from a scenario (tool-point speed by FK)."""

import numpy as np
import pytest
from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.evaluation.evaluator import Evaluator
from drakerelax.motion import SCurve

L, V, A, J = 2.6, 0.5, 0.3, 1.0  # m, m/s, m/s², m/s³


def seven_phase_min_time(length, v, a, j):
    """Closed form when the profile reaches both a and v: T = L/v + v/a + a/j."""
    assert v >= a * a / j and length >= v * (v / a + a / j)
    return length / v + v / a + a / j


@pytest.fixture(scope="module")
def law():
    return SCurve(10.0, V, A, J, path_length=L)


def switch_times(law, step=1e-3):
    """Times where the jerk changes, found by sampling and bisection (1e-12 s)."""
    t = np.arange(0.0, law.duration, step)
    jerk = law.evaluate(t)[3]
    switches = []
    for k in np.flatnonzero(np.abs(np.diff(jerk)) > 1e-9):
        low, high = t[k], t[k + 1]
        for _ in range(40):
            mid = 0.5 * (low + high)
            if abs(law.evaluate([mid])[3][0] - jerk[k]) < 1e-9:
                low = mid
            else:
                high = mid
        switches.append(0.5 * (low + high))
    return np.array(switches)


def test_scenario_key_builds_the_law():
    from drakerelax.scenario import build_motion_law, parse_spec

    spec = parse_spec(
        "motion_law: {s_curve: {duration: 8.0, max_speed: 0.5, "
        "max_acceleration: 1.0, max_jerk: 5.0}}"
    )
    assert isinstance(build_motion_law(spec), SCurve)


def test_continuous_up_to_acceleration(law):
    switches = switch_times(law)
    assert len(switches) >= 4  # a jerk-limited profile has several phases
    h = 1e-10
    before = law.evaluate(switches - h)
    after = law.evaluate(switches + h)
    # Across each jerk switch s, ṡ and s̈ change by no more than their bounded rates allow.
    bounds = np.array([V / L, A / L, J / L]) * 2 * h * 1.01 + 1e-15
    for k in range(3):
        assert np.max(np.abs(after[k] - before[k])) <= bounds[k], k
    # And ṡ, s̈ are the derivatives of s, ṡ (trapezoidal integration on a fine grid).
    t = np.linspace(0.0, law.duration, 200001)
    s, sd, sdd, _ = law.evaluate(t)
    dt = t[1] - t[0]
    # The trapezoid rule is exact up to dt³ s⁽⁴⁾ within a phase, dt² |Δs⃛| / 8 at a switch.
    assert np.max(np.abs(np.diff(s) - 0.5 * dt * (sd[1:] + sd[:-1]))) < dt**3 * A / L
    assert np.max(np.abs(np.diff(sd) - 0.5 * dt * (sdd[1:] + sdd[:-1]))) < dt**2 * J / L / 4


def test_within_tool_point_limits(law):
    t = np.linspace(0.0, law.duration, 100001)
    s, sd, sdd, sddd = law.evaluate(t)
    assert np.all(np.diff(s) >= 0)
    assert np.max(sd) * L <= V * (1 + 1e-12)
    assert np.max(np.abs(sdd)) * L <= A * (1 + 1e-12)
    assert np.max(np.abs(sddd)) * L <= J * (1 + 1e-12)
    assert np.max(np.abs(sddd)) * L == pytest.approx(J)  # the jerk limit is used


def test_boundary_values_exact(law):
    (s0, s1), (sd0, sd1), (sdd0, sdd1), _ = law.evaluate([0.0, law.duration])
    assert (s0, s1, sd0, sd1, sdd0, sdd1) == (0.0, 1.0, 0.0, 0.0, 0.0, 0.0)


def test_impossible_duration_states_the_shortest():
    shortest = seven_phase_min_time(L, V, A, J)  # 7.1667 s
    with pytest.raises(dr.MotionLawError, match=r"shortest possible duration is 7\.1667 s"):
        SCurve(0.9 * shortest, V, A, J, path_length=L)
    assert SCurve(shortest + 1e-6, V, A, J, path_length=L).duration == shortest + 1e-6


def s_curve_yaml(duration, v, a, j):
    text = small_carm_yaml()
    old = "  trapezoidal: {duration: 4.0, accel_fraction: 0.2, nodes: 11}"
    assert old in text
    return text.replace(
        old,
        f"  s_curve: {{duration: {duration}, max_speed: {v}, "
        f"max_acceleration: {a}, max_jerk: {j}}}",
    )


def test_from_scenario_tool_speed_by_fk():
    """The law binds to the nominal tool-path length; the tool point's speed along the
    path, re-derived by forward kinematics, stays within max_speed and reaches T."""
    scenario = dr.scenario_from_yaml(s_curve_yaml(4.0, 0.3, 0.5, 2.0))
    evaluator = Evaluator.of(scenario)
    initial = evaluator.initial()
    assert initial.feasibility.ok
    t = np.linspace(0.0, 4.0, 4001)
    p = scenario.robot.tool_positions(initial.trajectory.positions(t))
    speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / np.diff(t)
    length = np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))
    assert length == pytest.approx(2 * np.pi * 0.75 / 6, rel=0.02)  # a 60° arc, r 0.75 m
    assert np.max(speed) <= 0.3 * (1 + 1e-3)
    assert initial.trajectory.motion_law.duration == 4.0


def test_from_scenario_impossible_duration():
    scenario = dr.scenario_from_yaml(s_curve_yaml(2.0, 0.3, 0.5, 2.0))
    evaluator = Evaluator.of(scenario)
    with pytest.raises(
        dr.MotionLawError,
        match=r"motion_law\.s_curve\.duration: 2 s is too "
        r"short.*shortest possible duration is \d",
    ):
        evaluator.initial()
