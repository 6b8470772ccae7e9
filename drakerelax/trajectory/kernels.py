"""The trajectory builder's hot loops, compiled (numba): the arc length of the dense tool
points, the re-spline's not-a-knot coefficients and the sampling of the paths under the
motion law.

The re-spline does scipy's ``CubicSpline`` arithmetic (not-a-knot at both ends, the
tridiagonal system by LAPACK ``dgtsv``'s elimination with partial pivoting, then the
Hermite coefficients) with one change: each division by a knot interval or a pivot is
a multiplication by its reciprocal, computed once per knot. That takes 75,000 divisions
per case-A path down to 5,000 and moves the coefficients by round-off only (≤ 1e-12 of
each coefficient's scale against scipy, tests/test_pipeline.py). The sampling does
numpy's chain rule operation for operation. What both save over numpy is the
temporaries: numpy makes a (2,501 × 6) array per operation, about 40 of them per path,
where these loops keep each value in a register (benchmarks/bench_pipeline.py).
``cache=True`` keeps the compiled code between processes; the first call in a fresh
environment compiles it (a few seconds, once). ``error_model="numpy"`` makes a division
by zero give inf or nan, as numpy does, instead of raising.
"""

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def arc_length(p, sigma, length, shortest):
    """Normalised arc length of K polylines, numpy's sums in numpy's order.

    Parameters
    ----------
    p : ndarray, shape (K, D, 3)
        The points of each polyline.
    sigma : ndarray, shape (K, D)
        Filled with the distance along the polyline to each point over its length (nan
        or inf where the length is 0).
    length, shortest : ndarray, shape (K,)
        Filled with each polyline's length and its shortest step.
    """
    K, D = p.shape[0], p.shape[1]
    for k in range(K):
        arc, low = 0.0, np.inf
        sigma[k, 0] = 0.0
        for i in range(1, D):
            dx = p[k, i, 0] - p[k, i - 1, 0]
            dy = p[k, i, 1] - p[k, i - 1, 1]
            dz = p[k, i, 2] - p[k, i - 1, 2]
            step = np.sqrt(dx * dx + dy * dy + dz * dz)
            arc += step
            sigma[k, i] = arc
            low = min(low, step)
        length[k], shortest[k] = arc, low
        for i in range(D):
            sigma[k, i] = sigma[k, i] / arc


@njit(cache=True, error_model="numpy")
def not_a_knot(x, y, c):
    """Coefficients of the not-a-knot cubic splines through (x[k], y[k]) for every k.

    Parameters
    ----------
    x : ndarray, shape (K, m)
        Strictly increasing knots of each spline, m ≥ 4.
    y : ndarray, shape (K, m, nq)
    c : ndarray, shape (K, 4, m - 1, nq)
        Filled with the coefficients, scipy's PPoly layout (highest power first).

    Returns
    -------
    ndarray of bool, shape (K,)
        False where spline k's system is singular or its slopes are not finite (a
        repeated knot, a nan); its coefficients are then garbage.

    The slopes at the knots solve scipy's tridiagonal system (not-a-knot at both ends)
    by LAPACK ``dgtsv``'s algorithm, Gaussian elimination with partial pivoting; the
    coefficients are then those of scipy's ``CubicHermiteSpline``.
    """
    K, m, nq = y.shape
    ok = np.ones(K, np.bool_)
    dx = np.empty(m - 1)
    inv_dx = np.empty(m - 1)
    slope = np.empty((m - 1, nq))
    d = np.empty(m)  # diagonal
    du = np.zeros(m)  # first superdiagonal
    dl = np.zeros(m)  # subdiagonal
    du2 = np.zeros(m)  # second superdiagonal, filled by row interchanges
    s = np.empty((m, nq))  # right-hand side, then the slopes
    for k in range(K):
        for i in range(m - 1):
            dx[i] = x[k, i + 1] - x[k, i]
            inv_dx[i] = 1.0 / dx[i]
            for j in range(nq):
                slope[i, j] = (y[k, i + 1, j] - y[k, i, j]) * inv_dx[i]
        for i in range(1, m - 1):
            d[i] = 2 * (dx[i - 1] + dx[i])
            du[i] = dx[i - 1]
            dl[i - 1] = dx[i]
            for j in range(nq):
                s[i, j] = 3 * (dx[i] * slope[i - 1, j] + dx[i - 1] * slope[i, j])
        d_start = x[k, 2] - x[k, 0]
        d[0], du[0] = dx[1], d_start
        for j in range(nq):
            s[0, j] = (
                (dx[0] + 2 * d_start) * dx[1] * slope[0, j] + dx[0] * dx[0] * slope[1, j]
            ) / d_start
        d_end = x[k, m - 1] - x[k, m - 3]
        d[m - 1], dl[m - 2] = dx[m - 3], d_end
        for j in range(nq):
            s[m - 1, j] = (
                dx[m - 2] * dx[m - 2] * slope[m - 3, j]
                + (2 * d_end + dx[m - 2]) * dx[m - 3] * slope[m - 2, j]
            ) / d_end
        # Elimination (dgtsv): row i+1 against row i, or the two swapped when the
        # subdiagonal entry is the larger pivot.
        for i in range(m - 1):
            du2[i] = 0.0
            if abs(d[i]) >= abs(dl[i]):
                if d[i] == 0.0:
                    ok[k] = False
                    break
                fact = dl[i] / d[i]
                d[i + 1] = d[i + 1] - fact * du[i]
                for j in range(nq):
                    s[i + 1, j] = s[i + 1, j] - fact * s[i, j]
            else:
                fact = d[i] / dl[i]
                d[i] = dl[i]
                temp = d[i + 1]
                d[i + 1] = du[i] - fact * temp
                if i < m - 2:
                    du2[i] = du[i + 1]
                    du[i + 1] = -fact * du2[i]
                du[i] = temp
                for j in range(nq):
                    temp = s[i, j]
                    s[i, j] = s[i + 1, j]
                    s[i + 1, j] = temp - fact * s[i + 1, j]
        if not ok[k] or d[m - 1] == 0.0:
            ok[k] = False
            continue
        for j in range(nq):
            s[m - 1, j] = s[m - 1, j] / d[m - 1]
            s[m - 2, j] = (s[m - 2, j] - du[m - 2] * s[m - 1, j]) / d[m - 2]
        for i in range(m - 3, -1, -1):
            inv_d = 1.0 / d[i]
            for j in range(nq):
                s[i, j] = (s[i, j] - du[i] * s[i + 1, j] - du2[i] * s[i + 2, j]) * inv_d
        for i in range(m):
            for j in range(nq):
                if not np.isfinite(s[i, j]):
                    ok[k] = False
        for i in range(m - 1):
            for j in range(nq):
                t = (s[i, j] + s[i + 1, j] - 2 * slope[i, j]) * inv_dx[i]
                c[k, 0, i, j] = t * inv_dx[i]
                c[k, 1, i, j] = (slope[i, j] - s[i, j]) * inv_dx[i] - t
                c[k, 2, i, j] = s[i, j]
                c[k, 3, i, j] = y[k, i, j]
    return ok


@njit(cache=True, error_model="numpy")
def sample(x, c, s, sd, sd2, sd3, sdd, sddd, q, qd, qdd, qddd, extrema):
    """q = Q̃_k(s), q̇, q̈, q⃛ of every path on the grid of the motion law's values.

    Parameters
    ----------
    x : ndarray, shape (K, m)
        Knots of each path's spline (normalised arc length, from 0 to 1).
    c : ndarray, shape (K, 4, m - 1, nq)
        Its coefficients, scipy's PPoly layout.
    s, sd, sd2, sd3, sdd, sddd : ndarray, shape (N,)
        s, ṡ, ṡ², ṡ³, s̈, s⃛ of the motion law on the grid.
    q, qd, qdd, qddd : ndarray, shape (K, N, nq)
        Filled with the samples, by the chain rule
        q̇ = Q̃' ṡ, q̈ = Q̃'' ṡ² + Q̃' s̈, q⃛ = Q̃''' ṡ³ + 3 Q̃'' ṡ s̈ + Q̃' s⃛.

    extrema : ndarray, shape (K, 4, 2, nq)
        Filled with the smallest ([:, :, 0]) and largest ([:, :, 1]) sample of q, q̇, q̈
        and q⃛ per joint (nan when any sample is nan), for the limit test.

    The piece of a query σ (clipped to [0, 1]) is the last knot ≤ σ, kept within the
    spline's pieces, as ``searchsorted(x, σ, "right") - 1`` finds it; it is found by
    walking from the previous query's piece (s is monotone, so the walk is short).
    """
    K, m = x.shape
    nq = c.shape[3]
    extrema[:, :, 0] = np.inf
    extrema[:, :, 1] = -np.inf
    for k in range(K):
        p = 0
        for n in range(s.shape[0]):
            sigma = min(max(s[n], 0.0), 1.0)
            while p < m - 2 and x[k, p + 1] <= sigma:
                p += 1
            while p > 0 and x[k, p] > sigma:
                p -= 1
            h = sigma - x[k, p]
            for j in range(nq):
                c3, c2, c1, c0 = c[k, 0, p, j], c[k, 1, p, j], c[k, 2, p, j], c[k, 3, p, j]
                Q1 = (3.0 * c3 * h + 2.0 * c2) * h + c1
                Q2 = 6.0 * c3 * h + 2.0 * c2
                v0 = ((c3 * h + c2) * h + c1) * h + c0
                v1 = Q1 * sd[n]
                v2 = Q2 * sd2[n] + Q1 * sdd[n]
                v3 = 6.0 * c3 * sd3[n] + 3.0 * Q2 * sd[n] * sdd[n] + Q1 * sddd[n]
                q[k, n, j], qd[k, n, j], qdd[k, n, j], qddd[k, n, j] = v0, v1, v2, v3
                e = extrema[k, :, :, j]
                # min/max that keep a nan once one is in (no comparison with it is true).
                e[0, 0], e[0, 1] = _lower(e[0, 0], v0), _upper(e[0, 1], v0)
                e[1, 0], e[1, 1] = _lower(e[1, 0], v1), _upper(e[1, 1], v1)
                e[2, 0], e[2, 1] = _lower(e[2, 0], v2), _upper(e[2, 1], v2)
                e[3, 0], e[3, 1] = _lower(e[3, 0], v3), _upper(e[3, 1], v3)


@njit(cache=True, error_model="numpy", inline="always")
def _lower(low, v):
    return v if (v < low or v != v) else low


@njit(cache=True, error_model="numpy", inline="always")
def _upper(high, v):
    return v if (v > high or v != v) else high
