"""The warm-started LP against scipy's linprog solving each LP from scratch: the same
optimum after rows are added and bounds changed, and None where there is none."""

import numpy as np
from scipy.optimize import linprog

from drakerelax.search.warm_lp import WarmLP


def random_lp(rng, n, rows):
    A = rng.normal(size=(rows, n))
    A[rng.uniform(size=A.shape) < 0.5] = 0.0  # sparse rows, as the epigraph's limit rows
    b = rng.uniform(0.1, 1.0, rows)  # x = 0 is feasible
    return A, b


def test_warm_lp_matches_linprog_through_added_rows_and_new_bounds():
    rng = np.random.default_rng(5)
    for _ in range(20):
        n = int(rng.integers(2, 12))
        c = rng.normal(size=n)
        lo, hi = -rng.uniform(0.5, 2, n), rng.uniform(0.5, 2, n)
        A, b = random_lp(rng, n, 30)
        lp = WarmLP(c, lo, hi)
        lp.add_rows(A[:10], b[:10])
        steps = [(A[:10], b[:10], lo, hi), (A[:25], b[:25], lo, hi)]
        steps += [(A, b, 0.3 * lo, 0.5 * hi)]
        for k, (A_k, b_k, lo_k, hi_k) in enumerate(steps):
            if k == 1:
                lp.add_rows(A[10:25], b[10:25])
            if k == 2:
                lp.add_rows(A[25:], b[25:])
                lp.set_bounds(lo_k, hi_k)
            x = lp.solve()
            ref = linprog(c, A_ub=A_k, b_ub=b_k, bounds=list(zip(lo_k, hi_k)), method="highs")
            assert ref.status == 0
            assert np.all(A_k @ x <= b_k + 1e-9)
            assert np.all(x >= lo_k - 1e-9) and np.all(x <= hi_k + 1e-9)
            assert abs(c @ x - ref.fun) <= 1e-9 * max(1.0, abs(ref.fun))


def test_warm_lp_without_a_solution_gives_none():
    lp = WarmLP(np.array([1.0]), np.array([0.0]), np.array([1.0]))
    lp.add_rows(np.array([[-1.0]]), np.array([-2.0]))  # x ≥ 2, outside [0, 1]
    assert lp.solve() is None
    free = WarmLP(np.array([-1.0]), np.array([0.0]), np.array([np.inf]))
    assert free.solve() is None  # unbounded


def long_lp(rng, n=120, rows=1500):
    """A dense LP that takes the dual simplex hundreds of iterations."""
    A = rng.normal(size=(rows, n))
    lp = WarmLP(rng.normal(size=n), -np.full(n, 10.0), np.full(n, 10.0))
    lp.add_rows(A, rng.uniform(0.1, 1.0, rows))
    return lp


def test_an_iteration_limit_stops_a_long_lp():
    from highspy import HighsModelStatus

    rng = np.random.default_rng(3)
    n, rows = 120, 1500
    A, b, c = rng.normal(size=(rows, n)), rng.uniform(0.1, 1.0, rows), rng.normal(size=n)
    lp = WarmLP(c, -np.full(n, 10.0), np.full(n, 10.0), iteration_limit=10)
    lp.add_rows(A, b)
    assert lp.solve() is None
    assert lp.status == HighsModelStatus.kIterationLimit
    # The same LP unbounded by iterations is solved, to linprog's optimum.
    full = WarmLP(c, -np.full(n, 10.0), np.full(n, 10.0))
    full.add_rows(A, b)
    x = full.solve()
    ref = linprog(c, A_ub=A, b_ub=b, bounds=[(-10, 10)] * n, method="highs")
    assert full.status == HighsModelStatus.kOptimal
    assert abs(c @ x - ref.fun) <= 1e-7 * max(1.0, abs(ref.fun))


def test_the_time_left_of_a_run_stops_an_lp():
    """Inside a run whose budget is nearly spent, HiGHS stops (or does not start) and the
    run ends by its time budget; the scipy route too (its ``maxiter`` bound as well)."""
    import time

    from highspy import HighsModelStatus

    from drakerelax.errors import StopReason
    from drakerelax.search import warm_lp
    from drakerelax.search.core import Run

    rng = np.random.default_rng(4)
    lp = long_lp(rng, 200, 3000)
    seen = []

    def method(evaluator, start, settings, run):
        try:
            lp.solve()
        finally:
            seen.append(lp.status)

    class Start:  # what Run reads of its start
        cost = 1.0
        feasibility = type("F", (), {"ok": True, "violations": []})()

    run = Run(Start(), deadline=time.perf_counter() + 1e-3)
    run.execute(method, None, None)
    assert run.stopped_by is StopReason.TIME_BUDGET
    assert seen[0] in (None, HighsModelStatus.kTimeLimit)  # None: stopped before the solve
    # Past the deadline the scipy route raises too; with an iteration bound it stops.
    run = Run(Start(), deadline=time.perf_counter() - 1.0)

    def scipy_method(evaluator, start, settings, run):
        warm_lp.linprog(np.ones(2), bounds=[(0, 1)] * 2, method="highs")

    run.execute(scipy_method, None, None)
    assert run.stopped_by is StopReason.TIME_BUDGET
    A, b = rng.normal(size=(800, 80)), rng.uniform(0.1, 1.0, 800)
    res = warm_lp.linprog(
        rng.normal(size=80), A_ub=A, b_ub=b, bounds=[(-10, 10)] * 80, options={"maxiter": 5}
    )
    assert res.status == 1  # the iteration limit


def test_an_lp_started_from_a_neighbours_basis_reaches_linprogs_optimum_in_fewer_pivots():
    """The SLP's next LP: the same rows (by key) with perturbed coefficients, some rows
    gone and some new. Started from the last LP's basis it reaches the optimum linprog
    finds from scratch; its simplex iterations (work, not time) are fewer than a cold
    start's on the same LP."""
    rng = np.random.default_rng(11)
    n, rows = 40, 900
    for _ in range(3):
        c = rng.normal(size=n)
        A = rng.normal(size=(rows, n))
        b = rng.uniform(0.1, 1.0, rows)
        first = WarmLP(c, -np.ones(n), np.ones(n))
        first.add_rows(A, b, keys=[("row", k) for k in range(rows)])
        assert first.solve() is not None
        basis = first.basis()
        assert basis[1]  # some keyed rows bind
        # The neighbour: 5 % of the coefficients moved a little, 50 rows gone, 50 new.
        A2 = A + 0.02 * rng.normal(size=A.shape)
        keep = np.arange(50, rows)
        new = rng.normal(size=(50, n))
        A2 = np.vstack([A2[keep], new])
        b2 = np.concatenate([b[keep], rng.uniform(0.1, 1.0, 50)])
        keys = [("row", int(k)) for k in keep] + [("new", k) for k in range(50)]
        iterations = []
        for start in (True, False):
            lp = WarmLP(c, -np.ones(n), np.ones(n))
            lp.add_rows(A2, b2, keys=keys)
            if start:
                lp.start_from(basis)
            x = lp.solve()
            ref = linprog(c, A_ub=A2, b_ub=b2, bounds=[(-1, 1)] * n, method="highs")
            assert np.all(A2 @ x <= b2 + 1e-9)
            assert abs(c @ x - ref.fun) <= 1e-9 * max(1.0, abs(ref.fun))
            iterations.append(lp._highs.getInfo().simplex_iteration_count)
        assert iterations[0] < iterations[1]


def test_a_basis_of_another_width_is_ignored():
    lp = WarmLP(np.ones(3), -np.ones(3), np.ones(3))
    lp.add_rows(np.eye(3), np.ones(3), keys=["a", "b", "c"])
    other = WarmLP(np.ones(2), -np.ones(2), np.ones(2))
    other.add_rows(np.eye(2), np.ones(2), keys=["a", "b"])
    other.solve()
    lp.start_from(other.basis())  # two columns for three: no start, no error
    x = lp.solve()
    assert np.allclose(x, -1.0)
