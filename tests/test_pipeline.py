"""The fast builder and the batched pipeline re-derived: the re-spline against scipy's
``CubicSpline``, the whole builder against the former scipy-based construction (kept
here as the reference), the position-only forward kinematics against Drake's
``CalcRelativeTransform``, and ``Evaluator.evaluate_many`` against ``evaluate``."""

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import drakerelax as dr
from drakerelax.evaluator import Evaluator
from drakerelax.trajectory.builder import PathBatch, _not_a_knot


def reference_build(robot, via_q, motion_law, sample_rate_hz):
    """The builder as it was: scipy CubicSpline twice, full-pose batched FK."""
    via_q = np.asarray(via_q, float)
    n = via_q.shape[0]
    lam = np.linspace(0.0, 1.0, n)
    per_segment = max(2, math.ceil(sample_rate_hz * motion_law.duration / (n - 1)))
    lam_dense = np.linspace(0.0, 1.0, (n - 1) * per_segment + 1)
    q_dense = CubicSpline(lam, via_q, axis=0)(lam_dense)
    q_dense[::per_segment] = via_q
    p_dense = robot.tool_poses(q_dense)[1]
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p_dense, axis=0), axis=1))])
    sigma = arc / arc[-1]
    return CubicSpline(sigma, q_dense, axis=0), sigma[::per_segment], arc[-1]


def test_respline_is_scipy_cubic_spline_bit_for_bit():
    rng = np.random.default_rng(0)
    x = np.sort(rng.uniform(0, 1, (3, 400)), axis=1)
    y = rng.normal(size=(3, 400, 6))
    c = _not_a_knot(x, y)
    for k in range(3):
        np.testing.assert_array_equal(c[k], CubicSpline(x[k], y[k], axis=0).c)


def test_fast_builder_against_the_scipy_reference(case_a, via_q):
    robot, law, rate = case_a.robot, case_a.motion_law, case_a.sample_rate_hz
    fast = dr.build_trajectory(robot, via_q, law, rate)
    spline, via_sigma, length = reference_build(robot, via_q, law, rate)
    assert fast.path_length == pytest.approx(length, rel=1e-12)
    np.testing.assert_allclose(fast.via_sigma, via_sigma, rtol=0, atol=1e-12)
    sigma = np.linspace(0.0, 1.0, 7919)
    # Round-off in the dense samples (1e-16) comes back amplified by h^-order
    # (h = 1/2500) in the derivatives, as in any such construction: 1e-10 on the path
    # and its slope, then 1e-8 and 1e-6 of each derivative's scale (measured: 4e-10 and
    # ~1e-7 here).
    for order, tol in ((0, 1e-10), (1, 1e-10), (2, 1e-8), (3, 1e-6)):
        expected = spline(sigma, order)
        scale = np.max(np.abs(expected))
        np.testing.assert_allclose(fast.path(sigma, order), expected, rtol=0, atol=tol * scale)


@pytest.mark.parametrize("name", ["carm", "ur5e"])
def test_tool_positions_against_drake(name, request):
    robot = request.getfixturevalue(name)
    rng = np.random.default_rng(1)
    low = np.maximum(robot.position_lower, -math.pi)
    high = np.minimum(robot.position_upper, math.pi)
    Q = rng.uniform(low, high, (200, robot.num_positions))
    p = robot.tool_positions(Q)
    world = robot.plant.world_frame()
    for q, p_WG in zip(Q, p):
        robot.plant.SetPositions(robot.context, q)
        X_WG = robot.plant.CalcRelativeTransform(robot.context, world, robot.tool_frame)
        np.testing.assert_allclose(p_WG, X_WG.translation(), rtol=0, atol=1e-12)


def test_evaluate_many_is_evaluate_candidate_by_candidate(case_a):
    evaluator = Evaluator.of(case_a)
    base = evaluator.initial()
    candidates = []
    for i in range(0, len(base.u), 3):
        u = [u_k.copy() for u_k in base.u]
        u[i][1] += 0.01
        candidates.append(u)
    unreachable = [u_k.copy() for u_k in base.u]
    unreachable[4][0] = 50.0  # far outside the arm's reach
    candidates.insert(2, unreachable)
    evaluator.chunk = 3  # chunks that do not divide the batch
    before = evaluator.evaluations
    many = evaluator.evaluate_many(candidates, base=base, return_exceptions=True)
    assert evaluator.evaluations - before == len(candidates) - 1
    assert isinstance(many[2], dr.DrakeRelaxError)
    with pytest.raises(dr.DrakeRelaxError):
        evaluator.evaluate(unreachable, base=base)
    for u, batched in zip(candidates, many):
        if u is unreachable:
            continue
        single = evaluator.evaluate(u, base=base)
        assert batched.cost == single.cost
        assert batched.feasibility.ok == single.feasibility.ok
        for kind in ("q", "qd", "qdd", "qddd"):
            np.testing.assert_array_equal(
                getattr(batched.samples, kind), getattr(single.samples, kind)
            )
        t = np.linspace(0.0, case_a.motion_law.duration, 101)
        for a, b in zip(batched.trajectory.evaluate(t), single.trajectory.evaluate(t)):
            np.testing.assert_array_equal(a, b)


def test_batched_piece_search_steps_back_where_the_shift_rounds():
    """Path 1's knot sits one ulp above a query: shifted by 2, both round to one value."""
    m = 6
    x = np.tile(np.linspace(0.0, 1.0, m), (2, 1))
    query = 0.4
    x[1, 2] = np.nextafter(query, 1.0)
    assert x[1, 2] + 2.0 == query + 2.0
    c = np.zeros((2, 4, m - 1, 1))
    c[:, 3, :, 0] = np.arange(m - 1)  # Q̃ = the piece's index
    paths = PathBatch(x, c, None, None, None, [None, None])
    Q0 = paths.derivatives(np.array([query]))[0]
    assert Q0[1, 0, 0] == 1.0  # piece 1: x[1] = 0.2 <= 0.4 < x[2]
