"""The trajectory builder linearised (forward mode), compiled (numba).

:mod:`drakerelax.trajectory.tangents` holds one base path's quantities -- the dense
tool points' positional Jacobians, the arc-length steps, the re-spline's knots, slopes
and the factorisation of its not-a-knot system -- and these loops push one direction
of the via configurations through the builder at a time: the dense joint tangents, the
knot shift by a cumulative sum of the step tangents, the linearised re-spline (the
right-hand side of A(x) δs = δr − δA s, solved with the base's factorisation), the
coefficient tangents of every piece, and the chain rule at the samples. Each line is the
derivative of the line of :mod:`drakerelax.trajectory.kernels` it follows.
"""

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def factor(x, d, du, du2, fact, swap):
    """Factor the not-a-knot slope system of the knots x (m,), as ``kernels.not_a_knot``
    eliminates it (LAPACK ``dgtsv``: partial pivoting); fills d, du, du2, fact (m,) and
    swap (m,) for :func:`solve`. Returns False when the system is singular."""
    m = x.shape[0]
    dl = np.zeros(m)
    for i in range(1, m - 1):
        d[i] = 2 * ((x[i] - x[i - 1]) + (x[i + 1] - x[i]))
        du[i] = x[i] - x[i - 1]
        dl[i - 1] = x[i + 1] - x[i]
    d[0], du[0] = x[2] - x[1], x[2] - x[0]
    d[m - 1], dl[m - 2] = x[m - 2] - x[m - 3], x[m - 1] - x[m - 3]
    for i in range(m - 1):
        du2[i] = 0.0
        if abs(d[i]) >= abs(dl[i]):
            if d[i] == 0.0:
                return False
            swap[i] = False
            fact[i] = dl[i] / d[i]
            d[i + 1] = d[i + 1] - fact[i] * du[i]
        else:
            swap[i] = True
            fact[i] = d[i] / dl[i]
            d[i] = dl[i]
            temp = d[i + 1]
            d[i + 1] = du[i] - fact[i] * temp
            if i < m - 2:
                du2[i] = du[i + 1]
                du[i + 1] = -fact[i] * du2[i]
            du[i] = temp
    return d[m - 1] != 0.0


@njit(cache=True, error_model="numpy")
def solve(d, du, du2, fact, swap, r):
    """Solve the factored system for the right-hand sides r (m, nq), in place."""
    m, nq = r.shape
    for i in range(m - 1):
        if swap[i]:
            for j in range(nq):
                temp = r[i, j]
                r[i, j] = r[i + 1, j]
                r[i + 1, j] = temp - fact[i] * r[i + 1, j]
        else:
            for j in range(nq):
                r[i + 1, j] = r[i + 1, j] - fact[i] * r[i, j]
    for j in range(nq):
        r[m - 1, j] = r[m - 1, j] / d[m - 1]
        r[m - 2, j] = (r[m - 2, j] - du[m - 2] * r[m - 1, j]) / d[m - 2]
    for i in range(m - 3, -1, -1):
        for j in range(nq):
            r[i, j] = (r[i, j] - du[i] * r[i + 1, j] - du2[i] * r[i + 2, j]) / d[i]


@njit(cache=True, error_model="numpy")
def column_tangents(
    M,
    via,
    dq,
    Jp,
    e,
    sigma,
    length,
    knots,
    x,
    y,
    s,
    m,
    c,
    factors,
    piece,
    h,
    law,
    rows,
    rows_h,
    jerk,
    out,
):
    """The tangents of the samples along K directions of the via configurations.

    Parameters
    ----------
    M : ndarray, shape (D, n)
        The dense layout (dense joint samples = M @ via_q).
    via : ndarray of int, shape (K,)
        The via-point each direction moves ...
    dq : ndarray, shape (K, nq)
        ... and its configuration's tangent.
    Jp : ndarray, shape (D, 3, nq)
        Positional Jacobians of the dense tool points.
    e : ndarray, shape (D - 1, 3)
        Unit vectors of the dense steps.
    sigma : ndarray, shape (D,)
        Normalised arc length of the dense points; ``length`` the path length.
    knots : ndarray of int, shape (mk,)
        The dense indices of the re-spline's knots.
    x, y, s : ndarray, shapes (mk,), (mk, nq), (mk, nq)
        Knots, values and slopes of the re-spline; ``m`` (mk - 1, nq) its chord slopes,
        ``c`` (4, mk - 1, nq) its coefficients.
    factors : tuple
        :func:`factor`'s arrays (d, du, du2, fact, swap).
    piece, h : ndarray, shape (N,)
        Each sample's piece and its offset σ - x[piece].
    law : tuple of ndarray (N,)
        ṡ, ṡ², ṡ³, s̈, s⃛ on the grid.
    rows : ndarray of int, shape (R, 4)
        Extra rows (sample, joint, order 0/1/2/3 for q, q̇, q̈, q⃛, piece) whose tangents
        go in ``out``, each on the piece given (the sample's own, or a neighbour's);
        ``rows_h`` (R,) the sample's offset on that piece.
    jerk : ndarray, shape (K, N, nq)
        Filled with the jerk tangents.
    out : ndarray, shape (K, R)
        Filled with the extra rows' tangents.
    """
    D, nq = Jp.shape[0], Jp.shape[2]
    mk = x.shape[0]
    sd, sd2, sd3, sdd, sddd = law
    d_, du, du2, fact, swap = factors
    dqd = np.empty((D, nq))
    darc = np.empty(D)
    dx = np.empty(mk)
    dh = np.empty(mk - 1)
    dm = np.empty((mk - 1, nq))
    ds = np.empty((mk, nq))
    dc = np.empty((3, mk - 1, nq))
    for k in range(via.shape[0]):
        i_via = via[k]
        # Dense joint tangents and the tool points' (only through the arc length).
        px0, px1, px2 = 0.0, 0.0, 0.0
        darc[0] = 0.0
        for i in range(D):
            w = M[i, i_via]
            p0, p1, p2 = 0.0, 0.0, 0.0
            for j in range(nq):
                v = w * dq[k, j]
                dqd[i, j] = v
                p0 += Jp[i, 0, j] * v
                p1 += Jp[i, 1, j] * v
                p2 += Jp[i, 2, j] * v
            if i > 0:
                step = e[i - 1, 0] * (p0 - px0) + e[i - 1, 1] * (p1 - px1)
                darc[i] = darc[i - 1] + step + e[i - 1, 2] * (p2 - px2)
            px0, px1, px2 = p0, p1, p2
        dlength = darc[D - 1]
        for a in range(mk):
            i = knots[a]
            dx[a] = (darc[i] - sigma[i] * dlength) / length
        for a in range(mk - 1):
            hh = x[a + 1] - x[a]
            dh[a] = dx[a + 1] - dx[a]
            for j in range(nq):
                dy = dqd[knots[a + 1], j] - dqd[knots[a], j]
                dm[a, j] = (dy - m[a, j] * dh[a]) / hh
        # Right-hand side of the linearised slope system.
        for a in range(1, mk - 1):
            h0, h1 = x[a] - x[a - 1], x[a + 1] - x[a]
            for j in range(nq):
                alpha = 3 * m[a, j] - 2 * s[a, j] - s[a + 1, j]
                beta = 3 * m[a - 1, j] - s[a - 1, j] - 2 * s[a, j]
                chords = 3 * (h1 * dm[a - 1, j] + h0 * dm[a, j])
                ds[a, j] = dh[a - 1] * alpha + dh[a] * beta + chords
        h0, h1 = x[1] - x[0], x[2] - x[1]
        D0, dD0 = h0 + h1, dh[0] + dh[1]
        b = mk - 1
        g0, g1 = x[b - 1] - x[b - 2], x[b] - x[b - 1]  # h_{m-3}, h_{m-2}
        De, dDe = g0 + g1, dh[b - 2] + dh[b - 1]
        for j in range(nq):
            g = (h0 + 2 * D0) * h1 * m[0, j] + h0 * h0 * m[1, j]
            dg = (
                (dh[0] + 2 * dD0) * h1 * m[0, j]
                + (h0 + 2 * D0) * (dh[1] * m[0, j] + h1 * dm[0, j])
                + 2 * h0 * dh[0] * m[1, j]
                + h0 * h0 * dm[1, j]
            )
            ds[0, j] = -dh[1] * s[0, j] - dD0 * s[1, j] + dg / D0 - g * dD0 / (D0 * D0)
            g = g1 * g1 * m[b - 2, j] + (2 * De + g1) * g0 * m[b - 1, j]
            dg = (
                2 * g1 * dh[b - 1] * m[b - 2, j]
                + g1 * g1 * dm[b - 2, j]
                + (2 * dDe + dh[b - 1]) * g0 * m[b - 1, j]
                + (2 * De + g1) * (dh[b - 2] * m[b - 1, j] + g0 * dm[b - 1, j])
            )
            ds[b, j] = -dDe * s[b - 1, j] - dh[b - 2] * s[b, j] + dg / De - g * dDe / (De * De)
        solve(d_, du, du2, fact, swap, ds)
        # Coefficient tangents per piece (the Hermite coefficients of kernels.not_a_knot).
        for a in range(mk - 1):
            hh = x[a + 1] - x[a]
            inv = 1.0 / hh
            for j in range(nq):
                t = c[0, a, j] * hh
                dt = (ds[a, j] + ds[a + 1, j] - 2 * dm[a, j] - t * dh[a]) * inv
                dc[0, a, j] = (dt - c[0, a, j] * dh[a]) * inv
                dc[1, a, j] = (dm[a, j] - ds[a, j] - (m[a, j] - s[a, j]) * inv * dh[a]) * inv - dt
                dc[2, a, j] = ds[a, j]
        # The chain rule at the samples: q⃛ = Q''' ṡ³ + 3 Q'' ṡ s̈ + Q' s⃛, differentiated.
        for n in range(piece.shape[0]):
            a = piece[n]
            hn = h[n]
            dhn = -dx[a]
            for j in range(nq):
                c3, c2 = c[0, a, j], c[1, a, j]
                e3, e2, e1 = dc[0, a, j], dc[1, a, j], dc[2, a, j]
                Q2 = 6.0 * c3 * hn + 2.0 * c2
                dQ1 = (3.0 * e3 * hn + 2.0 * e2) * hn + e1 + Q2 * dhn
                dQ2 = 6.0 * e3 * hn + 2.0 * e2 + 6.0 * c3 * dhn
                jerk[k, n, j] = 6.0 * e3 * sd3[n] + 3.0 * dQ2 * sd[n] * sdd[n] + dQ1 * sddd[n]
        for r in range(rows.shape[0]):
            n, j, order, a = rows[r, 0], rows[r, 1], rows[r, 2], rows[r, 3]
            hn = rows_h[r]
            dhn = -dx[a]
            c3, c2, c1 = c[0, a, j], c[1, a, j], c[2, a, j]
            e3, e2, e1 = dc[0, a, j], dc[1, a, j], dc[2, a, j]
            Q1 = (3.0 * c3 * hn + 2.0 * c2) * hn + c1
            Q2 = 6.0 * c3 * hn + 2.0 * c2
            dQ1 = (3.0 * e3 * hn + 2.0 * e2) * hn + e1 + Q2 * dhn
            if order == 0:
                out[k, r] = ((e3 * hn + e2) * hn + e1) * hn + dqd[knots[a], j] + Q1 * dhn
            elif order == 1:
                out[k, r] = dQ1 * sd[n]
            elif order == 3:
                dQ2 = 6.0 * e3 * hn + 2.0 * e2 + 6.0 * c3 * dhn
                out[k, r] = 6.0 * e3 * sd3[n] + 3.0 * dQ2 * sd[n] * sdd[n] + dQ1 * sddd[n]
            else:
                dQ2 = 6.0 * e3 * hn + 2.0 * e2 + 6.0 * c3 * dhn
                out[k, r] = dQ2 * sd2[n] + dQ1 * sdd[n]
