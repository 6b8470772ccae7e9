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
