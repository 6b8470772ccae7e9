"""The epigraph LPs by DAQP (search/proximal_lp.py), against scipy's linprog on the same
LPs: the optimum within the proximal term's bound, the rows kept, a warm start from
another LP's active set, fixed columns, infeasibility, and the HiGHS fallback."""

import numpy as np
import pytest
import scipy.optimize

from drakerelax.search import proximal_lp
from drakerelax.search.proximal_lp import PROXIMAL, ProximalLP


def epigraph(seed, m=300, n=24, delta=0.05):
    """min t s.t. j0 + J d ≤ t, |d| ≤ delta: minimax's LP with random data."""
    rng = np.random.default_rng(seed)
    J, j0 = rng.normal(size=(m, n)), rng.normal(size=m) + 3.0
    c = np.zeros(n + 1)
    c[-1] = 1.0
    A = np.hstack([J, -np.ones((m, 1))])
    lo, hi = np.append(np.full(n, -delta), 0.0), np.append(np.full(n, delta), np.inf)
    return c, A, -j0, lo, hi, float(np.max(np.abs(j0)))


def reference(c, A, b, lo, hi):
    res = scipy.optimize.linprog(c, A_ub=A, b_ub=b, bounds=list(zip(lo, hi)), method="highs")
    assert res.status == 0
    return res.fun


def check_solution(x, c, A, b, lo, hi, scale):
    """Feasible to DAQP's tolerance, and optimal within the proximal term's bound."""
    assert np.all(A @ x <= b + 1e-7)
    assert np.all(x >= lo - 1e-9) and np.all(x <= hi + 1e-9)
    best = reference(c, A, b, lo, hi)
    # ½ w Σ (x_k / s_k)² ≤ ½ w (n + (t/scale)²): the QP's optimum is within that of the LP's.
    bound = 0.5 * PROXIMAL * scale * (c.size + (x[-1] / scale) ** 2)
    assert best - 1e-7 <= c @ x <= best + bound + 1e-9  # rows kept to 1e-8


@pytest.mark.parametrize("seed", range(6))
def test_optimum_matches_linprog(seed):
    c, A, b, lo, hi, scale = epigraph(seed)
    lp = ProximalLP(c, lo, hi, scale)
    lp.add_rows(A, b)
    x = lp.solve()
    assert lp.fallbacks == 0
    check_solution(x, c, A, b, lo, hi, scale)


def test_rows_added_bounds_changed_and_a_warm_start_by_key():
    c, A, b, lo, hi, scale = epigraph(7, m=400)
    lp = ProximalLP(c, lo, hi, scale)
    lp.add_rows(A[:250], b[:250], keys=list(range(250)))
    check_solution(lp.solve(), c, A[:250], b[:250], lo, hi, scale)
    lp.add_rows(A[250:], b[250:], keys=list(range(250, 400)))  # constraint generation
    check_solution(lp.solve(), c, A, b, lo, hi, scale)
    small_lo, small_hi = np.append(lo[:-1] / 4, 0.0), np.append(hi[:-1] / 4, np.inf)
    lp.set_bounds(small_lo, small_hi)  # a rejected step's smaller trust region
    check_solution(lp.solve(), c, A, b, small_lo, small_hi, scale)
    # The next LP: the same rows, shuffled, perturbed; started from the last active set.
    rng = np.random.default_rng(8)
    order = rng.permutation(400)
    A2 = A[order] + 1e-3 * rng.normal(size=A.shape) * (np.arange(A.shape[1]) < A.shape[1] - 1)
    b2 = b[order]
    basis = lp.basis()
    assert basis[1] and all(0 <= key < 400 for key in basis[1])
    warm = ProximalLP(c, small_lo, small_hi, scale)
    warm.add_rows(A2, b2, keys=order.tolist())
    warm.start_from(basis)
    check_solution(warm.solve(), c, A2, b2, small_lo, small_hi, scale)


def test_fixed_columns_stay_put():
    c, A, b, lo, hi, scale = epigraph(9)
    lo[[2, 5]], hi[[2, 5]] = 0.0, 0.0  # frozen coordinates (a singular IK)
    lp = ProximalLP(c, lo, hi, scale)
    lp.add_rows(A, b)
    x = lp.solve()
    assert x[2] == 0.0 and x[5] == 0.0
    check_solution(x, c, A, b, lo, hi, scale)


def test_infeasible_lp_has_no_solution():
    c = np.array([0.0, 1.0])
    lp = ProximalLP(c, [-1.0, 0.0], [1.0, np.inf], 1.0)
    lp.add_rows(np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([-0.5, -0.5]))  # x ≤ -½, x ≥ ½
    assert lp.solve() is None


def test_a_solve_daqp_does_not_finish_goes_to_highs(monkeypatch):
    c, A, b, lo, hi, scale = epigraph(10)

    def cycles(H, f, A, bupper, blower, sense, **settings):
        return np.zeros(f.size), 0.0, -2, {"lam": np.zeros(bupper.size)}  # DAQP_EXIT_CYCLE

    monkeypatch.setattr(proximal_lp.daqp, "solve", cycles)
    lp = ProximalLP(c, lo, hi, scale)
    lp.add_rows(A, b)
    x = lp.solve()
    assert lp.fallbacks == 1
    assert c @ x == pytest.approx(reference(c, A, b, lo, hi), rel=1e-9)
