"""Motion laws: derivatives by finite differences, boundary values, the trapezoidal law
against its closed form, and validation errors."""

import numpy as np
import pytest

import drakerelax as dr

T = 6.0


def nodes_values():
    """Node values of a smooth monotone law (min-jerk samples), perturbed a little."""
    rng = np.random.default_rng(0)
    tau = np.linspace(0, 1, 9)
    values = tau**3 * (10 - 15 * tau + 6 * tau**2)
    values[1:-1] += rng.uniform(-0.01, 0.01, 7)
    assert np.all(np.diff(values) > 0)
    return values


LAWS = {
    "trapezoidal": lambda: dr.Trapezoidal(T, 0.2, 11),
    "minimum_jerk": lambda: dr.MinimumJerk(T),
    "nodes": lambda: dr.Nodes(T, nodes_values()),
}
#: Knot times of the spline laws (where s⃛ jumps); none for the quintic.
KNOTS = {
    "trapezoidal": np.linspace(0, T, 11),
    "minimum_jerk": np.array([]),
    "nodes": np.linspace(0, T, 9),
}


@pytest.mark.parametrize("name", LAWS)
def test_derivatives_agree_with_finite_differences(name):
    law = LAWS[name]()
    rng = np.random.default_rng(0)
    h = 1e-5
    t = np.sort(rng.uniform(h, T - h, 400))
    s, sd, sdd, sddd = law.evaluate(t)
    plus, minus = law.evaluate(t + h), law.evaluate(t - h)
    fd = (plus - minus) / (2 * h)
    # s, ṡ, s̈ are C¹ at least, so their central differences are O(h²) accurate everywhere.
    scale = np.max(np.abs(law.evaluate(np.linspace(0, T, 2001))), axis=1)
    np.testing.assert_allclose(fd[0], sd, rtol=0, atol=1e-7 * scale[1])
    np.testing.assert_allclose(fd[1], sdd, rtol=0, atol=1e-7 * scale[2])
    # s⃛ of a cubic spline is piecewise constant: compare away from the knots only.
    away = np.min(np.abs(t[:, None] - KNOTS[name][None, :]), axis=1, initial=np.inf) > 2 * h
    assert away.sum() > 350
    np.testing.assert_allclose(fd[2][away], sddd[away], rtol=0, atol=1e-6 * scale[3])


@pytest.mark.parametrize("name", LAWS)
def test_boundary_values_and_monotone(name):
    law = LAWS[name]()
    s, sd, _, _ = law.evaluate([0.0, T])
    assert s[0] == 0.0 and s[1] == 1.0
    assert abs(sd[0]) <= 1e-15 and abs(sd[1]) <= 1e-15  # round-off only (7e-18 seen)
    t = np.linspace(0, T, 20001)
    values = law.evaluate(t)[0]
    assert np.all(np.diff(values) >= -1e-15)
    # Outside [0, T] the law holds still at its end values.
    outside = law.evaluate([-1.0, T + 1.0])
    np.testing.assert_array_equal(outside[0], [0.0, 1.0])
    np.testing.assert_array_equal(outside[1:], 0.0)


def test_minimum_jerk_closed_form():
    law = dr.MinimumJerk(T)
    t = np.linspace(0, T, 101)
    tau = t / T
    np.testing.assert_allclose(
        law.evaluate(t)[0], 10 * tau**3 - 15 * tau**4 + 6 * tau**5, atol=1e-14
    )
    assert np.all(np.abs(law.evaluate([0.0, T])[2]) < 1e-14)  # starts/ends with s̈ = 0


def test_trapezoidal_close_to_the_ideal_profile():
    law = dr.Trapezoidal(T, 0.2, 11)
    t = np.linspace(0, T, 60001)
    t_a = 0.2 * T
    v = 1.0 / (T - t_a)  # cruise speed 1/(0.8 T)
    a = v / t_a
    s_ideal = np.where(
        t < t_a,
        0.5 * a * t**2,
        np.where(t <= T - t_a, 0.5 * a * t_a**2 + v * (t - t_a), 1.0 - 0.5 * a * (T - t) ** 2),
    )
    sd_ideal = np.where(t < t_a, a * t, np.where(t <= T - t_a, v, a * (T - t)))
    s, sd, _, _ = law.evaluate(t)
    # Measured: max |s − s_ideal| = 1.53e-3; max ṡ = 1.0263 v; max |ṡ − ṡ_ideal| = 0.0718 v.
    assert np.max(np.abs(s - s_ideal)) <= 2e-3
    assert abs(np.max(sd) / v - 1.0) <= 0.03
    assert np.max(np.abs(sd - sd_ideal)) <= 0.08 * v
    # It interpolates the ideal profile at its 11 nodes.
    nodes = np.linspace(0, T, 11)
    k = np.searchsorted(t, nodes).clip(max=t.size - 1)
    np.testing.assert_allclose(s[k], s_ideal[k], atol=1e-12)


# ------------------------------------------------------------------------- validation


def test_non_monotone_nodes():
    with pytest.raises(dr.MotionLawError, match="monotone"):
        dr.Nodes(T, [0.0, 0.6, 0.4, 1.0])


def test_spline_overshoot_is_not_monotone():
    # Node values never decrease, but the clamped spline through them dips: check the dip
    # in the test, then that the law is refused.
    from scipy.interpolate import CubicSpline

    values = [0.0, 0.0, 0.0, 1.0, 1.0]
    spline = CubicSpline(np.linspace(0, T, 5), values, bc_type=((1, 0.0), (1, 0.0)))
    assert np.min(spline(np.linspace(0, T, 10001), 1)) < -1e-3
    with pytest.raises(dr.MotionLawError, match="monotone"):
        dr.Nodes(T, values)


@pytest.mark.parametrize("values", [[0.1, 0.5, 1.0], [0.0, 0.5, 0.9], [0.0, 0.5, 1.0 + 1e-6]])
def test_nodes_end_values(values):
    with pytest.raises(dr.MotionLawError, match=r"s\(0\) = 0 to s\(T\) = 1"):
        dr.Nodes(T, values)


@pytest.mark.parametrize(
    "make",
    [
        lambda d: dr.Trapezoidal(d, 0.2, 11),
        lambda d: dr.MinimumJerk(d),
        lambda d: dr.Nodes(d, [0.0, 0.5, 1.0]),
    ],
)
@pytest.mark.parametrize("duration", [0.0, -1.0, float("nan")])
def test_non_positive_duration(make, duration):
    with pytest.raises(dr.MotionLawError, match="duration"):
        make(duration)


def test_trapezoidal_parameter_errors():
    with pytest.raises(dr.MotionLawError, match="accel_fraction"):
        dr.Trapezoidal(T, 0.6, 11)
    with pytest.raises(dr.MotionLawError, match="nodes"):
        dr.Trapezoidal(T, 0.2, 2)
