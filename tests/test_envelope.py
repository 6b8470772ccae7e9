"""The speed envelope (toppra): closed-form minimum time, and agreement with the grid check.

Every expectation is re-derived here: the closed-form bang-bang time of a one-joint
move, and the joint velocities and accelerations of time-scaled laws by the chain rule,
judged by the sampled-grid check.
"""

import math

import numpy as np
import pytest
from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.check import speed_envelope, trajectory_envelope
from drakerelax.trajectory import Samples, build_trajectory, sample_times

ONE_JOINT_URDF = """<?xml version="1.0"?>
<robot name="one_joint">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="1"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="{velocity}" effort="100"/>
  </joint>
  <joint name="tip_weld" type="fixed">
    <parent link="arm"/><child link="tip"/><origin xyz="0.5 0 0"/>
  </joint>
</robot>
"""


def closed_form_min_time(distance, v_max, a_max):
    """Rest-to-rest bang-bang time along a straight joint path: accelerate, cruise at
    v_max if it is reached, decelerate."""
    if distance >= v_max**2 / a_max:
        return distance / v_max + v_max / a_max
    return 2.0 * math.sqrt(distance / a_max)


@pytest.fixture(scope="module")
def one_joint_robot(tmp_path_factory):
    path = tmp_path_factory.mktemp("one_joint") / "one_joint.urdf"
    path.write_text(ONE_JOINT_URDF.format(velocity=1.5))
    return dr.Robot(str(path), "tip", base_frame="base", acceleration_limits=[2.0])


@pytest.mark.parametrize("q_end", [2.5, 0.6])  # cruise at 1.5 rad/s reached / not reached
def test_one_joint_minimum_time_matches_closed_form(one_joint_robot, q_end):
    q0 = -0.4
    law = dr.MinimumJerk(4.0)
    trajectory = build_trajectory(one_joint_robot, [[q0], [q_end]], law, 250)
    # The tool point moves on a circle, so the joint path is linear in arc length.
    sigma = np.linspace(0, 1, 11)
    assert np.allclose(trajectory.path(sigma)[:, 0], q0 + sigma * (q_end - q0), atol=1e-9)
    envelope = trajectory_envelope(
        trajectory, one_joint_robot.velocity_limits, one_joint_robot.acceleration_limits
    )
    expected = closed_form_min_time(q_end - q0, 1.5, 2.0)
    assert envelope.min_duration_s == pytest.approx(expected, rel=0.01)


def test_path_without_robot_matches_closed_form():
    """speed_envelope takes any path(sigma, order): two joints, the slower one binds."""
    delta = np.array([1.2, -3.0])

    def path(sigma, order=0):
        sigma = np.atleast_1d(sigma)[:, None]
        if order == 0:
            return sigma * delta
        return np.ones_like(sigma) * delta if order == 1 else np.zeros_like(sigma) * delta

    v, a = np.array([1.0, 2.0]), np.array([5.0, 4.0])
    envelope = speed_envelope(path, v, a)
    # In σ: velocity limit min(v/|Δ|), acceleration limit min(a/|Δ|), distance 1.
    expected = closed_form_min_time(1.0, np.min(v / np.abs(delta)), np.min(a / np.abs(delta)))
    assert envelope.min_duration_s == pytest.approx(expected, rel=0.01)


class _Scaled(dr.MotionLaw):
    """s_k(t) = s(t · T / T_k): a law's shape played over T_k instead of T."""

    kind = "scaled"

    def __init__(self, evaluate_shape, shape_duration, duration):
        self._shape, self._T, self.duration = evaluate_shape, shape_duration, duration

    def _evaluate(self, t):
        c = self._T / self.duration
        s, sd, sdd, sddd = self._shape(t * c)
        return np.vstack([s, sd * c, sdd * c**2, sddd * c**3])


def grid_samples(trajectory, law, rate_hz=250):
    """The joint path under ``law`` on the grid k / rate, by the chain rule."""
    t = sample_times(law.duration, rate_hz)
    s, sd, sdd, sddd = law.evaluate(t)
    s = np.clip(s, 0.0, 1.0)
    Q1, Q2, Q3 = (trajectory.path(s, k) for k in (1, 2, 3))
    sd, sdd, sddd = sd[:, None], sdd[:, None], sddd[:, None]
    return Samples(
        t,
        trajectory.path(s),
        Q1 * sd,
        Q2 * sd**2 + Q1 * sdd,
        Q3 * sd**3 + 3 * Q2 * sd * sdd + Q1 * sddd,
        trajectory.joint_names,
    )


def speed_factor(samples, robot):
    """How much faster the sampled law could be played before the grid check fails."""
    return max(
        np.max(np.abs(samples.qd) / robot.velocity_limits),
        math.sqrt(np.max(np.abs(samples.qdd) / robot.acceleration_limits)),
    )


@pytest.fixture(scope="module")
def carm_envelope(case_a, initial):
    robot = case_a.robot
    return trajectory_envelope(initial.trajectory, robot.velocity_limits, robot.acceleration_limits)


def test_scaled_law_agrees_with_grid_check(case_a, initial, carm_envelope):
    """The case-A law's shape, played just faster / slower than where the grid check
    says it touches a limit: infeasible / feasible for both the grid check and the
    envelope. The envelope judges on toppra's σ grid, the check on the time grid."""
    robot, trajectory, law = case_a.robot, initial.trajectory, case_a.motion_law
    T_touch = law.duration * speed_factor(grid_samples(trajectory, law), robot)
    assert T_touch < law.duration  # case A keeps its limits with 3 % to spare
    for factor, feasible in ((0.99, False), (1.01, True)):
        scaled = _Scaled(law.evaluate, law.duration, factor * T_touch)
        grid_ok = dr.check_limits(grid_samples(trajectory, scaled), robot).ok
        margin = carm_envelope.envelope.margin_of(scaled)
        assert grid_ok is feasible, factor
        assert margin.ok is feasible, (factor, margin)
        # The toppra envelope alone (ṡ against ṡ*) sees the same: on case A the law
        # binds on a velocity limit that the time-optimal profile runs along.
        assert bool(np.max(margin.speed_ratio) <= 1.0) is feasible, factor


def test_time_optimal_law_agrees_with_grid_check(case_a, initial, carm_envelope):
    """toppra's own time-optimal law played over 0.99 / 1.01 × min_duration_s breaks /
    keeps the limits on the grid: min_duration_s is the true minimum to within 1 %."""
    envelope = carm_envelope.envelope
    T_min = envelope.min_duration_s

    def shape(t):
        sigma, sd, sdd = envelope.time_optimal(t)
        return sigma, sd, sdd, np.zeros_like(sd)

    for factor, feasible in ((0.99, False), (1.01, True)):
        law = _Scaled(shape, T_min, factor * T_min)
        samples = grid_samples(initial.trajectory, law, rate_hz=1000)
        assert dr.check_limits(samples, case_a.robot).ok is feasible, factor
    assert T_min < case_a.motion_law.duration * carm_envelope.margin


def test_optimize_reports_the_envelope():
    scenario = dr.scenario_from_yaml(small_carm_yaml())
    result = dr.optimize(scenario, iterations=0)
    summary = result.summary()
    robot = scenario.robot
    expected = speed_factor(result.trajectory.sample(250), robot)
    assert summary["envelope_margin"] == pytest.approx(expected, rel=0.01)
    assert 0.0 < summary["min_duration_s"] < summary["duration_s"] * summary["envelope_margin"]
    assert 0.0 <= summary["envelope_margin_time_s"] <= summary["duration_s"]
    assert summary["envelope_limit"]
    assert summary["initial_envelope"]["margin"] == pytest.approx(expected, rel=0.01)
