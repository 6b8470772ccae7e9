"""The jerk the cost grid does not see, re-derived: the values at the re-spline's knots
and beside the law's breaks against the trajectory sampled at 20 kHz (where every piece
holds samples), their tangents against central differences of real evaluations, and a
minimax result whose reported cost is its jerk at any resolution (DESIGN.md: refining
a resolution leaves the cost within 1 %)."""

import numpy as np

import drakerelax as dr
from drakerelax.search.linear_model import analytic_model
from drakerelax.search.parameter_sets import StepSpace
from drakerelax.trajectory.knot_ends import (
    break_times,
    knot_end_jerk,
    max_jerk_off_grid,
    off_grid_values,
)

#: Dense enough that every re-spline piece of case A (≈ 3 ms) holds 60 samples.
FINE_HZ = 20_000.0


def case_a():
    return dr.Evaluator.of(dr.load_scenario(dr.bundled_scenario("carm_case_a")))


def interior(evaluator, space, seed, scale=0.3):
    base = evaluator.initial()
    d = np.random.default_rng(seed).uniform(-scale, scale, space.n)
    return evaluator.evaluate(space.apply(base.u, None, d)[0], base)


def test_off_grid_peak_is_the_dense_sampling_max():
    evaluator = case_a()
    space = StepSpace(evaluator.volumes)
    for seed in (0, 1):
        trajectory = interior(evaluator, space, seed).trajectory
        dense = np.abs(trajectory.sample(FINE_HZ).qddd).max()
        grid = np.abs(trajectory.sample(250.0).qddd).max()
        peak = max(grid, max_jerk_off_grid(trajectory))
        # The dense max lies between samples 50 µs apart: within 0.1 % of the peak.
        assert abs(peak - dense) <= 1e-3 * dense, (peak, dense)


def test_knot_values_kept_on_the_law_are_each_paths_own():
    """The knot times and side values kept per law (the acceptance test and the
    Jacobian at one path share them) are each path's own, whichever was asked first:
    against each trajectory's jerk an instant inside the pieces."""
    evaluator = case_a()
    space = StepSpace(evaluator.volumes)
    a, b = (interior(evaluator, space, seed).trajectory for seed in (3, 4))
    assert a.motion_law is b.motion_law
    knot_end_jerk(a), knot_end_jerk(b)
    for trajectory in (a, b, a):
        K = knot_end_jerk(trajectory)
        x = trajectory._path.x
        t = trajectory.motion_law.time_at(x[[700, 1900]])
        for k, t_k in zip((700, 1900), t):
            left = trajectory.evaluate(np.array([t_k - 1e-7]))[3][0]
            right = trajectory.evaluate(np.array([t_k + 1e-7]))[3][0]
            scale = np.max(np.abs(K[:, k]))
            assert np.max(np.abs(K[0, k] - left)) < 1e-3 * scale
            assert np.max(np.abs(K[1, k] - right)) < 1e-3 * scale


def test_knot_ends_are_each_pieces_own_limits():
    """Each side's value is the trajectory's jerk an instant inside that piece."""
    trajectory = interior(case_a(), StepSpace(case_a().volumes), 2).trajectory
    x = trajectory._path.x
    t = trajectory.motion_law.time_at(x)  # the law's own bisection, not the table
    K = knot_end_jerk(trajectory)
    dt = 1e-7
    for k in (5, 400, 1250, x.size - 3):
        left = trajectory.evaluate(np.array([t[k] - dt]))[3][0]
        right = trajectory.evaluate(np.array([t[k] + dt]))[3][0]
        scale = np.max(np.abs(K[:, k]))
        assert np.max(np.abs(K[0, k] - left)) < 1e-3 * scale
        assert np.max(np.abs(K[1, k] - right)) < 1e-3 * scale
    b = break_times(trajectory.motion_law)
    assert b.size == 2 * trajectory.motion_law.breaks.size > 0


def test_knot_and_break_rows_match_central_differences():
    """The rows the LP bounds off the grid, against central differences of the values
    of real evaluations at u ± h (the same knot, side, joint). The step is 4e-3 of a
    range: the quotient's error grows as the step shrinks (on a radial column 0.24 %
    at 4e-3, 1.3 % at 1e-3, 4 % at 2.5e-4 of the largest), the round-off of a third
    derivative over pieces 1/2,500 long, not the model's. Rows whose knot crosses a
    law break between u − h and u + h change their s⃛ there (a jump, no derivative)
    and are skipped."""
    evaluator = case_a()
    space = StepSpace(evaluator.volumes)
    base = interior(evaluator, space, 3)
    model = analytic_model(evaluator, space, None, base, 0.3)
    values, G = model.across
    rows = model.across_rows
    N, m = base.samples.t.size, base.trajectory._path.x.size
    knot = (rows[:, 0] >= N) & (rows[:, 0] < N + m)
    assert knot.sum() > 20
    k, j = rows[knot, 0] - N, rows[knot, 1]
    side = np.where(rows[knot, 2] == -1, 0, 1)
    np.testing.assert_allclose(values[knot], knot_end_jerk(base.trajectory)[side, k, j])
    breaks = base.trajectory.motion_law.breaks
    step = 4e-3
    for column in np.random.default_rng(4).choice(space.n, 8, replace=False):
        ends, times = [], []
        for sign in (1, -1):
            d = np.zeros(space.n)
            d[column] = sign * step
            trajectory = evaluator.evaluate(space.apply(base.u, None, d)[0], base).trajectory
            ends.append(knot_end_jerk(trajectory)[side, k, j])
            times.append(trajectory.motion_law.time_at(trajectory._path.x[k]))
        crossed = np.any(
            np.sign(times[0][:, None] - breaks) != np.sign(times[1][:, None] - breaks), axis=1
        )
        cd = (ends[0] - ends[1]) / (2 * step)
        error = np.abs(G[knot, column] - cd)[~crossed] / np.max(np.abs(cd))
        assert crossed.mean() < 0.1
        assert np.quantile(error, 0.99) < 5e-3, (column, np.quantile(error, 0.99))


def test_minimax_reports_the_jerk_of_its_trajectory_at_any_resolution():
    """The exact Jacobian once put a jerk peak inside a re-spline piece between two grid
    samples: 0.201 reported, 0.384 at 20 kHz. Now the reported cost is the trajectory's."""
    scenario = dr.load_scenario(dr.bundled_scenario("carm_case_a"))
    result = dr.optimize(scenario, method="minimax", max_evaluations=1000)
    assert result.cost < 0.3 * result.initial_cost
    dense = np.abs(result.trajectory.sample(FINE_HZ).qddd).max()
    assert dense <= 1.01 * result.cost, (dense, result.cost)


def test_off_grid_values_at_an_index_are_those_of_the_whole_set():
    """What a finite-difference column computes (the values near the max only) against
    the whole set, the path's end knots and a break's sides included."""
    evaluator = case_a()
    trajectory = interior(evaluator, StepSpace(evaluator.volumes), 5).trajectory
    every = off_grid_values(trajectory)
    m, nq = trajectory._path.x.size, trajectory._path.c.shape[2]
    index = np.random.default_rng(6).choice(every.size, 400, replace=False)
    ends = [0, nq - 1, m * nq - 1, m * nq, 2 * m * nq - 1, 2 * m * nq, every.size - 1]
    index = np.concatenate([index, ends])
    np.testing.assert_array_equal(off_grid_values(trajectory, index), every[index])
    assert every.size == 2 * m * nq + trajectory.motion_law.breaks.size * 2 * nq
