"""The fast builder and the batched pipeline re-derived: the re-spline against scipy's
``CubicSpline``, the whole builder against the former scipy-based construction (kept
here as the reference), the position-only forward kinematics against Drake's
``CalcRelativeTransform``, and ``Evaluator.evaluate_many`` against ``evaluate``."""

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import drakerelax as dr
from drakerelax.evaluation.evaluator import Evaluator
from drakerelax.trajectory.builder import PathBatch, Samples, _not_a_knot, build_paths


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


def test_respline_is_scipy_cubic_spline():
    rng = np.random.default_rng(0)
    x = np.sort(rng.uniform(0, 1, (3, 400)), axis=1)
    y = rng.normal(size=(3, 400, 6))
    # Spline 2 starts with two short intervals before a long one: the elimination
    # swaps rows there (dgtsv's partial pivoting), which the kernel must do alike.
    x[2, :4] = [0.0, 1e-3, 2e-3, 0.5]
    x[2, 4:] = np.linspace(0.6, 1.0, 396)
    c, ok = _not_a_knot(x, y)
    assert ok.all()
    for k in range(3):
        expected = CubicSpline(x[k], y[k], axis=0).c
        # Reciprocals for divisions: round-off, measured ≤ 2e-13 of each row's scale on
        # these ill-spaced knots.
        for row in range(4):
            scale = np.max(np.abs(expected[row]))
            np.testing.assert_allclose(c[k, row], expected[row], rtol=0, atol=1e-12 * scale)


def test_singular_respline_is_reported_per_path():
    x = np.tile(np.linspace(0.0, 1.0, 8), (2, 1))
    x[1, 3] = x[1, 2]  # a repeated knot: a zero interval
    _, ok = _not_a_knot(x, np.ones((2, 8, 1)))
    assert ok.tolist() == [True, False]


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


def test_sampling_finds_the_pieces_searchsorted_finds():
    """The kernel walks from piece to piece; on queries that fall on knots, between
    them, outside [0, 1] and out of order it must pick searchsorted's piece."""
    m = 6
    x = np.tile(np.linspace(0.0, 1.0, m), (2, 1))
    x[1, 2] = np.nextafter(0.4, 1.0)
    c = np.zeros((2, 4, m - 1, 1))
    c[:, 3, :, 0] = np.arange(m - 1)  # Q̃ = the piece's index
    query = np.array([-0.5, 0.0, 0.2, 0.4, 0.4, 0.95, 1.0, 1.7, 0.3, 0.0, 0.6])
    ones = np.ones_like(query)
    (q, _, _, _), _ = PathBatch(x, c, None, None, None, [None, None]).sample((query, *[ones] * 5))
    for k in range(2):
        sigma = np.clip(query, 0.0, 1.0)
        expected = np.clip(np.searchsorted(x[k], sigma, side="right") - 1, 0, m - 2)
        np.testing.assert_array_equal(q[k, :, 0], expected)


def test_compiled_sincos_is_within_one_ulp_of_libm():
    from drakerelax.robot.chain_kernel import sincos

    rng = np.random.default_rng(3)
    x = np.concatenate(
        [
            rng.uniform(-4 * math.pi, 4 * math.pi, 100_000),
            np.arange(-16, 17) * (math.pi / 4),  # quadrant boundaries and their halves
            [0.0, -0.0, 1e-300, 5e-9, -7.5e-5, 123456.7, -3.0e7],  # tiny, and beyond 1e5
        ]
    )
    s, c = sincos(x)
    for mine, libm in ((s, np.sin(x)), (c, np.cos(x))):
        ulp = np.spacing(np.maximum(np.abs(libm), np.finfo(float).tiny))
        assert np.max(np.abs(mine - libm) / ulp) <= 1.0


def test_limit_test_on_extrema_is_the_sample_by_sample_check(case_a):
    """within_limits_many (from the kernel's per-joint extrema) against check_limits (the
    per-sample report) on paths that keep and break each kind of limit."""
    from drakerelax.check.limits import check_limits, within_limits_many

    evaluator = Evaluator.of(case_a)
    base = evaluator.initial()
    robot = case_a.robot
    paths = build_paths(robot, base.q[None], case_a.motion_law.duration, case_a.sample_rate_hz)
    t, values = evaluator.law_grid(case_a.motion_law)
    (q, qd, qdd, qddd), extrema = paths.sample(values)
    samples = Samples(t, q[0], qd[0], qdd[0], qddd[0], robot.joint_names)
    peak_speed = np.max(np.abs(qd[0]), axis=0)
    saved = robot.velocity_limits
    try:
        for scale in (1.5, 1.0 + 1e-12, 0.999):  # inside, touching (within slack), beyond
            robot.velocity_limits = peak_speed * scale
            assert within_limits_many(extrema, robot)[0] == check_limits(samples, robot).ok
            assert check_limits(samples, robot).ok == (scale > 1.0)
    finally:
        robot.velocity_limits = saved


def test_changed_volumes_are_the_unequal_ones():
    from drakerelax.evaluation.evaluator import _changed

    rng = np.random.default_rng(4)
    base = [rng.normal(size=size) for size in (3, 3, 6, 0, 4, 3)]
    for _ in range(50):
        u = [b.copy() for b in base]
        for i in rng.choice(len(u), size=rng.integers(0, 4), replace=False):
            if u[i].size:
                u[i][rng.integers(u[i].size)] = rng.choice([rng.normal(), np.nan])
        expected = [i for i, (a, b) in enumerate(zip(u, base)) if not np.array_equal(a, b)]
        assert _changed(u, base) == expected
