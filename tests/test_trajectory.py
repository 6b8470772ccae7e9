"""The trajectory builder on the case-A arc: via-points reached, arc length follows the
law, analytic derivatives match finite differences, and the jerk does not depend on
the discretisation."""

import numpy as np
import pytest

import drakerelax as dr

RATE = 250.0


@pytest.fixture(scope="module")
def trajectory(carm, via_q, motion_law):
    return dr.build_trajectory(carm, via_q, motion_law, RATE)


def max_jerk(trajectory, rate_hz):
    """max |q⃛| over joints and the grid t = k / rate_hz, computed here."""
    t = np.arange(int(round(trajectory.duration * rate_hz)) + 1) / rate_hz
    return float(np.max(np.abs(trajectory.evaluate(t)[3])))


def arc_fraction(robot, trajectory, t):
    """Normalised cumulative chord length of the tool point along q(t) on the grid t."""
    p = robot.tool_positions(trajectory.positions(t))
    chord = np.linalg.norm(np.diff(p, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(chord)])
    return arc / arc[-1], arc[-1]


def test_via_points_are_reached(trajectory, via_q, motion_law):
    t_via = trajectory.via_times
    assert t_via[0] == 0.0 and t_via[-1] == motion_law.duration
    assert np.all(np.diff(t_via) > 0)
    np.testing.assert_allclose(trajectory.positions(t_via), via_q, rtol=0, atol=1e-9)
    q, *_ = trajectory.evaluate(t_via)
    np.testing.assert_allclose(q, via_q, rtol=0, atol=1e-9)


def test_arc_length_follows_the_motion_law(carm, trajectory, via_q, motion_law):
    t = np.linspace(0.0, motion_law.duration, 20001)
    q = trajectory.positions(t)
    # The batched FK agrees with the plant on a few of the samples.
    plant, context = carm.plant, carm.plant.CreateDefaultContext()
    p = carm.tool_positions(q)
    for k in np.random.default_rng(0).choice(t.size, 8, replace=False):
        plant.SetPositions(context, q[k])
        X = plant.CalcRelativeTransform(context, plant.world_frame(), carm.tool_frame)
        np.testing.assert_allclose(p[k], X.translation(), atol=1e-12)
    sigma, length = arc_fraction(carm, trajectory, t)
    s = motion_law.evaluate(t)[0]
    # Measured: max |σ − s| = 1.8e-7.
    assert np.max(np.abs(sigma - s)) <= 1e-3
    # The arc is a 200° sweep of radius 0.75 m, wobbling within the ±0.02 m, ±6° cones.
    assert 0.75 * np.radians(200) * 0.98 < length < 0.75 * np.radians(200) * 1.2
    # And the via-points sit at their arc fraction: s(t_i) equals the FK arc fraction.
    t_via = trajectory.via_times
    sigma_via = np.interp(t_via, t, sigma)
    np.testing.assert_allclose(motion_law.evaluate(t_via)[0], sigma_via, atol=1e-3)


def _interval_means(f, t, h, n=2001):
    """Mean of f over [t−h, t+h] for each t (trapezoid rule on n points)."""
    offsets = np.linspace(-h, h, n)
    values = f((t[:, None] + offsets[None, :]).ravel()).reshape(t.size, n, -1)
    weights = np.full(n, 1.0)
    weights[[0, -1]] = 0.5
    return np.einsum("k,tkj->tj", weights, values) / (n - 1)


def test_derivatives_agree_with_finite_differences(trajectory, motion_law):
    """(f(t+h) − f(t−h)) / 2h is exactly the mean of f' over [t−h, t+h]; compare with
    that mean of the analytic derivative (by fine quadrature, so the jumps of q⃛ at the
    re-spline knots and the law's knots are harmless), and pointwise where no knot is
    near."""
    rng = np.random.default_rng(0)
    h = 1e-4
    t = np.sort(rng.uniform(h, motion_law.duration - h, 150))
    plus, minus = trajectory.evaluate(t + h), trajectory.evaluate(t - h)
    grid = np.linspace(0, motion_law.duration, 5001)
    scales = [np.max(np.abs(d)) for d in trajectory.evaluate(grid)]
    for order in (1, 2, 3):
        fd = (plus[order - 1] - minus[order - 1]) / (2 * h)
        mean = _interval_means(lambda x, k=order: trajectory.evaluate(x)[k], t, h)
        # Measured relative residuals: 2e-12 (q̇), 9e-13 (q̈), 8e-7 (q⃛).
        np.testing.assert_allclose(fd, mean, rtol=0, atol=1e-5 * scales[order])
        if order < 3:  # q̇, q̈ are continuous: pointwise too, O(h²); measured 2e-8, 4e-7
            np.testing.assert_allclose(
                fd, trajectory.evaluate(t)[order], rtol=0, atol=1e-5 * scales[order]
            )
    # Pointwise q⃛ at most points (measured: 98.7 % of them; the rest have a knot of the
    # re-spline within h, where q⃛ jumps).
    fd3 = (plus[2] - minus[2]) / (2 * h)
    close = np.all(np.abs(fd3 - trajectory.evaluate(t)[3]) <= 1e-4 * scales[3], axis=1)
    assert close.mean() > 0.8


def test_sample_grid(trajectory, motion_law):
    samples = trajectory.sample(RATE)
    t = np.arange(int(round(motion_law.duration * RATE)) + 1) / RATE
    np.testing.assert_allclose(samples.t, t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(samples.qddd, trajectory.evaluate(t)[3], rtol=0, atol=0)
    assert dr.max_joint_jerk(samples) == pytest.approx(max_jerk(trajectory, RATE), rel=1e-15)


# -------------------------------------------------------- the cost is not a discretisation


def test_jerk_does_not_depend_on_the_sample_rate(trajectory):
    at_250, at_500 = max_jerk(trajectory, 250), max_jerk(trajectory, 500)
    # Measured: identical (change 0 %).
    assert abs(at_500 / at_250 - 1) < 0.01


@pytest.mark.parametrize(
    "resolution",
    [
        dr.Resolution(arc_length=2),
        dr.Resolution(respline=1),
        dr.Resolution(arc_length=2, respline=2),
    ],
    ids=["arc_length=2", "respline=1", "arc_length=2,respline=2"],
)
def test_jerk_does_not_depend_on_the_builder_resolution(
    carm, via_q, motion_law, trajectory, resolution
):
    refined = dr.build_trajectory(carm, via_q, motion_law, RATE, resolution)
    # The same trajectory (positions), to the accuracy of the arc length:
    t = np.linspace(0, motion_law.duration, 2001)
    np.testing.assert_allclose(refined.positions(t), trajectory.positions(t), atol=1e-3)
    # Measured changes of max_joint_jerk from the default: +0.16 % (arc_length=2),
    # 0 % (respline=1 is the default), −0.011 % (arc_length=2, respline=2).
    change = max_jerk(refined, RATE) / max_jerk(trajectory, RATE) - 1
    assert abs(change) < 0.01


def test_too_few_respline_knots_underestimate_the_jerk(carm, via_q, motion_law, trajectory):
    # 75 dense samples per knot interval: 2500 / 75 ≈ 33 knots, about one per via-point
    # interval and a half, which smooths the arc-length map.
    coarse = dr.build_trajectory(carm, via_q, motion_law, RATE, dr.Resolution(respline=75))
    # Measured: 26.74 vs 35.61 rad/s³, an under-estimate of 24.9 %.
    assert max_jerk(coarse, RATE) <= 0.9 * max_jerk(trajectory, RATE)
