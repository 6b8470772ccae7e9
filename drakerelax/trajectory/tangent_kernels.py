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
def step_gradients(Jp, e, G, Gp):
    """G[d] = Jp[d+1]ᵀ e[d] and Gp[d] = Jp[d]ᵀ e[d]: each dense step's length gradient
    with respect to its end and start configuration."""
    for d in range(e.shape[0]):
        for j in range(Jp.shape[2]):
            G[d, j] = (
                Jp[d + 1, 0, j] * e[d, 0] + Jp[d + 1, 1, j] * e[d, 1] + Jp[d + 1, 2, j] * e[d, 2]
            )
            Gp[d, j] = Jp[d, 0, j] * e[d, 0] + Jp[d, 1, j] * e[d, 1] + Jp[d, 2, j] * e[d, 2]


@njit(cache=True, error_model="numpy")
def end_rows(x, s, m, dh, dm, r):
    """Rows 0 and mk - 1 of the linearised slope system's right-hand side, r (mk, nq),
    for the interval tangents dh (mk - 1,) and chord-slope tangents dm (mk - 1, nq)."""
    b = x.shape[0] - 1
    h0, h1 = x[1] - x[0], x[2] - x[1]
    D0, dD0 = h0 + h1, dh[0] + dh[1]
    g0, g1 = x[b - 1] - x[b - 2], x[b] - x[b - 1]  # h_{m-3}, h_{m-2}
    De, dDe = g0 + g1, dh[b - 2] + dh[b - 1]
    for j in range(r.shape[1]):
        g = (h0 + 2 * D0) * h1 * m[0, j] + h0 * h0 * m[1, j]
        dg = (
            (dh[0] + 2 * dD0) * h1 * m[0, j]
            + (h0 + 2 * D0) * (dh[1] * m[0, j] + h1 * dm[0, j])
            + 2 * h0 * dh[0] * m[1, j]
            + h0 * h0 * dm[1, j]
        )
        r[0, j] = -dh[1] * s[0, j] - dD0 * s[1, j] + dg / D0 - g * dD0 / (D0 * D0)
        g = g1 * g1 * m[b - 2, j] + (2 * De + g1) * g0 * m[b - 1, j]
        dg = (
            2 * g1 * dh[b - 1] * m[b - 2, j]
            + g1 * g1 * dm[b - 2, j]
            + (2 * dDe + dh[b - 1]) * g0 * m[b - 1, j]
            + (2 * De + g1) * (dh[b - 2] * m[b - 1, j] + g0 * dm[b - 1, j])
        )
        r[b, j] = -dDe * s[b - 1, j] - dh[b - 2] * s[b, j] + dg / De - g * dDe / (De * De)


@njit(cache=True, error_model="numpy")
def column_tangents(
    W,
    via,
    dq,
    G,
    Gp,
    sigma,
    length,
    knots,
    x,
    s,
    m,
    c,
    PQ,
    Z,
    factors,
    piece,
    K5,
    law,
    rows,
    rows_h,
    rows_dt,
    jerk,
    out,
):
    """The tangents of the samples along K directions of the via configurations.

    Everything is linear in the direction, and the dense joint tangents of a direction
    that moves via-point i by dq are W[i] ⊗ dq (the dense layout's column), so what does
    not depend on dq is precomputed per base path (:class:`tangents.PathLinearisation`):

    W : ndarray, shape (n, D)
        The dense layout, transposed.
    G, Gp : ndarray, shape (D - 1, nq)
        Jpᵀ e of each dense step's end and start point: the step's length tangent is
        W[i, d] G[d-1]·dq - W[i, d-1] Gp[d-1]·dq.
    knots, x, s, m, c
        The re-spline: knot indices (mk,), knots, slopes (mk, nq), chord slopes and
        coefficients (4, mk - 1, nq).
    PQ : ndarray, shape (2, mk, nq)
        The interior right-hand side's coefficients on the interval tangents δh[a-1]
        and δh[a] (the part through the knot shifts).
    Z : ndarray, shape (n, mk)
        The slope tangents of via-point i's value part per unit dq (one solve per
        via-point, shared by its joints and columns).
    factors : tuple
        :func:`factor`'s arrays (d, du, du2, fact, swap).
    piece : ndarray, shape (N,)
    K5 : ndarray, shape (5, N, nq)
        Each jerk tangent's coefficients on δs[a], δs[a+1], (W[i, a+1] - W[i, a]) dq,
        δx[a] and δx[a+1] of its piece a.
    law : tuple of ndarray (N,)
        ṡ, ṡ², ṡ³, s̈, s⃛ on the grid, for ``rows``.
    rows : ndarray of int, shape (R, 4)
        Extra rows (sample, joint, order 0/1/2/3 for q, q̇, q̈, q⃛, piece) whose tangents
        go in ``out``, each on the piece given (the sample's own, or a neighbour's);
        ``rows_h`` (R,) the sample's offset on that piece. Order 4 (5) is the jerk at
        the time of the knot that starts (ends) the piece, the time moving with the knot:
        the fixed-time jerk's tangent plus ``rows_dt`` (R,) times the knot's shift δx
        (rows_dt = q⁗ / ṡ there: the time moves by δx / ṡ).
    jerk : ndarray, shape (K, N, nq)
        Filled with the jerk tangents.
    out : ndarray, shape (K, R)
        Filled with the extra rows' tangents.
    """
    D, nq = G.shape[0] + 1, G.shape[1]
    mk = x.shape[0]
    sd, sd2, sd3, sdd, sddd = law
    d_, du, du2, fact, swap = factors
    darc = np.empty(D)
    dx = np.empty(mk)
    dh = np.empty(mk - 1)
    dm = np.empty((mk - 1, nq))
    ds = np.empty((mk, nq))
    dw = np.empty(mk)
    for k in range(via.shape[0]):
        i_via = via[k]
        darc[0] = 0.0
        for d in range(1, D):
            a_end, a_start = 0.0, 0.0
            for j in range(nq):
                a_end += G[d - 1, j] * dq[k, j]
                a_start += Gp[d - 1, j] * dq[k, j]
            darc[d] = darc[d - 1] + W[i_via, d] * a_end - W[i_via, d - 1] * a_start
        dlength = darc[D - 1]
        for a in range(mk):
            i = knots[a]
            dx[a] = (darc[i] - sigma[i] * dlength) / length
        for a in range(mk - 1):
            dh[a] = dx[a + 1] - dx[a]
            dw[a] = W[i_via, knots[a + 1]] - W[i_via, knots[a]]
        for a in (0, 1, mk - 3, mk - 2):  # the x part of the chord slopes, for the ends
            for j in range(nq):
                dm[a, j] = -m[a, j] * dh[a] / (x[a + 1] - x[a])
        for a in range(1, mk - 1):
            for j in range(nq):
                ds[a, j] = PQ[0, a, j] * dh[a - 1] + PQ[1, a, j] * dh[a]
        end_rows(x, s, m, dh, dm, ds)
        solve(d_, du, du2, fact, swap, ds)
        for a in range(mk):
            z = Z[i_via, a]
            for j in range(nq):
                ds[a, j] += z * dq[k, j]
        for n in range(piece.shape[0]):
            a = piece[n]
            x0, x1, w = dx[a], dx[a + 1], dw[a]
            for j in range(nq):
                jerk[k, n, j] = (
                    K5[0, n, j] * ds[a, j]
                    + K5[1, n, j] * ds[a + 1, j]
                    + K5[2, n, j] * (w * dq[k, j])
                    + K5[3, n, j] * x0
                    + K5[4, n, j] * x1
                )
        for r in range(rows.shape[0]):
            n, j, order, a = rows[r, 0], rows[r, 1], rows[r, 2], rows[r, 3]
            hn = rows_h[r]
            dhn = -dx[a]
            hh = x[a + 1] - x[a]
            inv = 1.0 / hh
            c3, c2, c1 = c[0, a, j], c[1, a, j], c[2, a, j]
            dmj = (dw[a] * dq[k, j] - m[a, j] * dh[a]) * inv
            t = c3 * hh
            dt = (ds[a, j] + ds[a + 1, j] - 2 * dmj - t * dh[a]) * inv
            e3 = (dt - c3 * dh[a]) * inv
            e2 = (dmj - ds[a, j] - (m[a, j] - s[a, j]) * inv * dh[a]) * inv - dt
            e1 = ds[a, j]
            Q1 = (3.0 * c3 * hn + 2.0 * c2) * hn + c1
            Q2 = 6.0 * c3 * hn + 2.0 * c2
            dQ1 = (3.0 * e3 * hn + 2.0 * e2) * hn + e1 + Q2 * dhn
            dQ2 = 6.0 * e3 * hn + 2.0 * e2 + 6.0 * c3 * dhn
            if order >= 4:  # at a moving knot: the fixed-time jerk, then the time shift
                knot = a if order == 4 else a + 1
                out[k, r] = (
                    6.0 * e3 * sd3[n]
                    + 3.0 * dQ2 * sd[n] * sdd[n]
                    + dQ1 * sddd[n]
                    + rows_dt[r] * dx[knot]
                )
            elif order == 0:
                e0 = W[i_via, knots[a]] * dq[k, j]
                out[k, r] = ((e3 * hn + e2) * hn + e1) * hn + e0 + Q1 * dhn
            elif order == 1:
                out[k, r] = dQ1 * sd[n]
            elif order == 2:
                out[k, r] = dQ2 * sd2[n] + dQ1 * sdd[n]
            else:
                out[k, r] = 6.0 * e3 * sd3[n] + 3.0 * dQ2 * sd[n] * sdd[n] + dQ1 * sddd[n]
