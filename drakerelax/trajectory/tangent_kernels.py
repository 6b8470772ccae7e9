"""The trajectory builder linearised (forward mode), compiled (numba).

:mod:`drakerelax.trajectory.tangents` holds one base path's quantities -- the dense
tool points' positional Jacobians, the arc-length steps, the re-spline's knots, slopes
and the factorisation of its not-a-knot system -- and these loops push all directions
of the via configurations through the builder at once (the directions the innermost
axis, contiguous, as the LP takes the Jacobian's rows): the dense joint tangents, the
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
        _eliminate(i, swap[i], fact[i], r)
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
def end_rows(x, s, m, dx, r):
    """Rows 0 and mk - 1 of the linearised slope system's right-hand side, r (mk, nq, K),
    for the knot shifts dx (mk, K) of K directions (the chord slopes' tangents
    there are their x part, -m δh / h: the value part is :func:`knot_tangents`' Z)."""
    b = x.shape[0] - 1
    nq, K = r.shape[1], r.shape[2]
    h0, h1 = x[1] - x[0], x[2] - x[1]
    D0 = h0 + h1
    g0, g1 = x[b - 1] - x[b - 2], x[b] - x[b - 1]  # h_{m-3}, h_{m-2}
    De = g0 + g1
    for j in range(nq):
        for k in range(K):
            dh0, dh1 = dx[1, k] - dx[0, k], dx[2, k] - dx[1, k]
            dhe0, dhe1 = dx[b - 1, k] - dx[b - 2, k], dx[b, k] - dx[b - 1, k]
            dD0, dDe = dh0 + dh1, dhe0 + dhe1
            dm0 = -m[0, j] * dh0 / (x[1] - x[0])
            dm1 = -m[1, j] * dh1 / (x[2] - x[1])
            dme0 = -m[b - 2, j] * dhe0 / (x[b - 1] - x[b - 2])
            dme1 = -m[b - 1, j] * dhe1 / (x[b] - x[b - 1])
            g = (h0 + 2 * D0) * h1 * m[0, j] + h0 * h0 * m[1, j]
            dg = (
                (dh0 + 2 * dD0) * h1 * m[0, j]
                + (h0 + 2 * D0) * (dh1 * m[0, j] + h1 * dm0)
                + 2 * h0 * dh0 * m[1, j]
                + h0 * h0 * dm1
            )
            r[0, j, k] = -dh1 * s[0, j] - dD0 * s[1, j] + dg / D0 - g * dD0 / (D0 * D0)
            g = g1 * g1 * m[b - 2, j] + (2 * De + g1) * g0 * m[b - 1, j]
            dg = (
                2 * g1 * dhe1 * m[b - 2, j]
                + g1 * g1 * dme0
                + (2 * dDe + dhe1) * g0 * m[b - 1, j]
                + (2 * De + g1) * (dhe0 * m[b - 1, j] + g0 * dme1)
            )
            r[b, j, k] = -dDe * s[b - 1, j] - dhe0 * s[b, j] + dg / De - g * dDe / (De * De)


@njit(cache=True, error_model="numpy")
def knot_tangents(
    M, via, dqT, G, Gp, sigma, length, knots, x, s, m, PQ, ZT, factors, dx, dw, ds, Mv
):
    """The re-spline's tangents along K directions of the via configurations, direction k
    moving via configuration ``via[k]`` by ``dqT[:, k]`` (nq,).

    Everything is linear in the direction, and the dense joint tangents of a direction
    that moves via-point i by dq are M[:, i] ⊗ dq (the dense layout's column), so what
    does not depend on dq is precomputed per base path (:class:`tangents.PathLinearisation`).
    The directions are the innermost axis of every array here, so each loop below runs
    over all K at once (contiguous, vectorised).

    M : ndarray, shape (D, n)
        The dense layout.
    G, Gp : ndarray, shape (D - 1, nq)
        Jpᵀ e of each dense step's end and start point: the step's length tangent is
        M[d, i] G[d-1]·dq - M[d-1, i] Gp[d-1]·dq.
    knots, x, s, m
        The re-spline: knot indices (mk,), knots, slopes (mk, nq) and chord slopes.
    PQ : ndarray, shape (2, mk, nq)
        The interior right-hand side's coefficients on the interval tangents δh[a-1]
        and δh[a] (the part through the knot shifts).
    ZT : ndarray, shape (mk, n)
        The slope tangents of via-point i's value part per unit dq (one solve per
        via-point, shared by its joints and columns).
    factors : tuple
        :func:`factor`'s arrays (d, du, du2, fact, swap).
    dx : ndarray, shape (mk, K)
        Filled with the knot shifts δx.
    dw : ndarray, shape (mk - 1, K)
        Filled with M[knots[a+1], i] - M[knots[a], i]: a piece's chord value tangent per dq.
    ds : ndarray, shape (mk, nq, K)
        Filled with the slope tangents δs.
    Mv : ndarray, shape (D, K)
        Work space (M's columns of the directions' via-points).
    """
    D, nq = G.shape[0] + 1, G.shape[1]
    mk, K = x.shape[0], via.shape[0]
    d_, du, du2, fact, swap = factors
    # The via-points' columns of M, contiguous over the directions.
    for d in range(D):
        for k in range(K):
            Mv[d, k] = M[d, via[k]]
    # The arc length's tangent by a cumulative sum of the steps', kept at the knots.
    darc = np.zeros(K)
    a_end, a_start = np.empty(K), np.empty(K)
    a = 0
    if knots[0] == 0:
        dx[0, :] = 0.0
        a = 1
    for d in range(1, D):
        a_end[:] = 0.0
        a_start[:] = 0.0
        for j in range(nq):
            g, gp = G[d - 1, j], Gp[d - 1, j]
            for k in range(K):
                a_end[k] += g * dqT[j, k]
                a_start[k] += gp * dqT[j, k]
        for k in range(K):
            darc[k] = darc[k] + Mv[d, k] * a_end[k] - Mv[d - 1, k] * a_start[k]
        if a < mk and knots[a] == d:
            dx[a, :] = darc
            a += 1
    for a in range(mk):
        i = knots[a]
        for k in range(K):
            dx[a, k] = (dx[a, k] - sigma[i] * darc[k]) / length
    for a in range(mk - 1):
        w0, w1 = Mv[knots[a]], Mv[knots[a + 1]]
        for k in range(K):
            dw[a, k] = w1[k] - w0[k]
    # The linearised not-a-knot system, solved for all directions at once (as
    # :func:`solve`): its interior right-hand side built row by row as the elimination
    # reaches it.
    end_rows(x, s, m, dx, ds)
    r = ds.reshape(mk, nq * K)
    for i in range(mk - 1):
        if i + 1 < mk - 1:
            for j in range(nq):
                p, q = PQ[0, i + 1, j], PQ[1, i + 1, j]
                for k in range(K):
                    ds[i + 1, j, k] = p * (dx[i + 1, k] - dx[i, k]) + q * (
                        dx[i + 2, k] - dx[i + 1, k]
                    )
        _eliminate(i, swap[i], fact[i], r)
    # The back substitution, and each row's value part (Z ⊗ dq) once the rows above
    # no longer read it.
    Zv = np.empty(K)
    for i in range(mk - 1, -1, -1):
        pivot = 1.0 / d_[i]  # (a product vectorises, a quotient here did not)
        if i == mk - 1:
            for jk in range(nq * K):
                r[i, jk] = r[i, jk] * pivot
        elif i == mk - 2:
            for jk in range(nq * K):
                r[i, jk] = (r[i, jk] - du[i] * r[i + 1, jk]) * pivot
        else:
            for jk in range(nq * K):
                r[i, jk] = (r[i, jk] - du[i] * r[i + 1, jk] - du2[i] * r[i + 2, jk]) * pivot
        if i + 2 < mk:
            _add_values(i + 2, ZT, via, dqT, ds, Zv)
    _add_values(1, ZT, via, dqT, ds, Zv)
    _add_values(0, ZT, via, dqT, ds, Zv)


@njit(cache=True, error_model="numpy")
def _add_values(a, ZT, via, dqT, ds, Zv):
    """ds[a] += Z[via, a] ⊗ dq: a knot's slope tangents' value part."""
    for k in range(via.shape[0]):
        Zv[k] = ZT[a, via[k]]
    for j in range(ds.shape[1]):
        for k in range(via.shape[0]):
            ds[a, j, k] += Zv[k] * dqT[j, k]


@njit(cache=True, error_model="numpy")
def sample_tangents(M, via, dqT, knots, dx, dw, ds, piece, K5, rows, C, jerk, out):
    """The samples' tangents along K directions from :func:`knot_tangents`' dx, dw, ds.

    piece : ndarray, shape (N,)
    K5 : ndarray, shape (5, N, nq)
        Each jerk tangent's coefficients on δs[a], δs[a+1], (M[knots[a+1], i] -
        M[knots[a], i]) dq, δx[a] and δx[a+1] of its piece a.
    rows : ndarray of int, shape (R, 4)
        Extra rows (sample, joint, order, piece) whose tangents go in ``out``.
    C : ndarray, shape (R, 6)
        Their coefficients (:func:`row_coefficients`).
    jerk : ndarray, shape (N, nq, K)
        Filled with the jerk tangents.
    out : ndarray, shape (R, K)
        Filled with the extra rows' tangents.
    """
    nq, K = ds.shape[1], ds.shape[2]
    for n in range(piece.shape[0]):
        a = piece[n]
        for j in range(nq):
            k0, k1, k2, k3, k4 = K5[0, n, j], K5[1, n, j], K5[2, n, j], K5[3, n, j], K5[4, n, j]
            for k in range(K):
                jerk[n, j, k] = (
                    k0 * ds[a, j, k]
                    + k1 * ds[a + 1, j, k]
                    + k2 * (dw[a, k] * dqT[j, k])
                    + k3 * dx[a, k]
                    + k4 * dx[a + 1, k]
                )
    # (In their own order: the producers' runs of ascending pieces read the knots'
    # tangents nearly in order, and the rows are written in order.)
    Mv = np.empty(K)
    for e in range(rows.shape[0]):
        j, a = rows[e, 1], rows[e, 3]
        c0, c1, c2, c3, c4, c5 = C[e, 0], C[e, 1], C[e, 2], C[e, 3], C[e, 4], C[e, 5]
        for k in range(K):
            out[e, k] = (
                c0 * ds[a, j, k]
                + c1 * ds[a + 1, j, k]
                + c2 * (dw[a, k] * dqT[j, k])
                + c3 * dx[a, k]
                + c4 * dx[a + 1, k]
            )
        if c5 != 0.0:  # a q row: the knot's own value tangent
            for k in range(K):
                Mv[k] = M[knots[a], via[k]]
            for k in range(K):
                out[e, k] += c5 * (Mv[k] * dqT[j, k])


@njit(cache=True, error_model="numpy")
def _eliminate(i, swapped, f, r):
    """Step i of :func:`solve`'s forward elimination on the rows r (m, width)."""
    if swapped:
        for j in range(r.shape[1]):
            temp = r[i, j]
            r[i, j] = r[i + 1, j]
            r[i + 1, j] = temp - f * r[i + 1, j]
    else:
        for j in range(r.shape[1]):
            r[i + 1, j] = r[i + 1, j] - f * r[i, j]


@njit(cache=True, error_model="numpy")
def row_coefficients(x, s, m, c, rows, rows_h, rows_dt, law, C):
    """Each extra row's tangent as a linear function of δs[a, j], δs[a+1, j],
    (M[knots[a+1], i] - M[knots[a], i]) dq_j, δx[a], δx[a+1] and M[knots[a], i] dq_j of
    its piece a: the six coefficients, C (R, 6), the chain below taken on unit inputs.

    rows : ndarray of int, shape (R, 4)
        (sample, joint, order 0/1/2/3 for q, q̇, q̈, q⃛, piece), each on the piece given
        (the sample's own, or a neighbour's); ``rows_h`` (R,) the sample's offset on
        that piece. Order 4 (5) is the jerk at the time of the knot that starts (ends)
        the piece, the time moving with the knot: the fixed-time jerk's tangent plus
        ``rows_dt`` (R,) times the knot's shift δx (rows_dt = q⁗ / ṡ there: the time
        moves by δx / ṡ).
    law : tuple of ndarray
        ṡ, ṡ², ṡ³, s̈, s⃛ at the rows' times (indexed by their sample).
    """
    sd, sd2, sd3, sdd, sddd = law
    e3, e2 = np.empty(5), np.empty(5)
    for r in range(rows.shape[0]):
        n, j, order, a = rows[r, 0], rows[r, 1], rows[r, 2], rows[r, 3]
        hn = rows_h[r]
        hh = x[a + 1] - x[a]
        inv = 1.0 / hh
        c3, c2, c1 = c[0, a, j], c[1, a, j], c[2, a, j]
        ma, sa = m[a, j], s[a, j]
        Q1 = (3.0 * c3 * hn + 2.0 * c2) * hn + c1
        Q2 = 6.0 * c3 * hn + 2.0 * c2
        t = c3 * hh
        # The piece's coefficient tangents per unit input, lanes (δs[a], δs[a+1], δw dq,
        # δx[a], δx[a+1]) (δh[a] = δx[a+1] - δx[a]; the offset's tangent is -δx[a]).
        I2 = inv * inv
        dt3, dt4 = inv * (t - 2 * inv * ma), -inv * (t - 2 * inv * ma)
        e3[0], e3[1], e3[2] = I2, I2, -2 * I2 * inv
        e3[3], e3[4] = inv * (dt3 + c3), inv * (dt4 - c3)
        slope = inv * (ma + (ma - sa))
        e2[0], e2[1], e2[2] = -2 * inv, -inv, 3 * I2
        e2[3], e2[4] = inv * slope - dt3, -inv * slope - dt4
        sdn, sd2n, sd3n, sddn, stn = sd[n], sd2[n], sd3[n], sdd[n], sddd[n]
        for u in range(5):
            dQ1 = (3.0 * e3[u] * hn + 2.0 * e2[u]) * hn
            dQ2 = 6.0 * e3[u] * hn + 2.0 * e2[u]
            if u == 0:
                dQ1 += 1.0
            elif u == 3:
                dQ1 -= Q2
                dQ2 -= 6.0 * c3
            if order == 0:
                value = ((e3[u] * hn + e2[u]) * hn + (1.0 if u == 0 else 0.0)) * hn
                value -= Q1 if u == 3 else 0.0
            elif order == 1:
                value = dQ1 * sdn
            elif order == 2:
                value = dQ2 * sd2n + dQ1 * sddn
            else:
                value = 6.0 * e3[u] * sd3n + 3.0 * dQ2 * sdn * sddn + dQ1 * stn
            C[r, u] = value
        C[r, 5] = 1.0 if order == 0 else 0.0  # a q row: the knot's own value tangent
        if order >= 4:  # at a moving knot: the fixed-time jerk, then the time shift
            C[r, 3 if order == 4 else 4] += rows_dt[r]


@njit(cache=True, error_model="numpy")
def neighbour_jerk(c, x, sigma, piece, shift, sd, sd3, sdd, sddd, out):
    """The jerk of every sample on the piece ``shift`` (±1) from its own, out (N, nq)
    (0 where there is none): 6 c₃ ṡ³ + 3 Q̃″ ṡ s̈ + Q̃′ s⃛ at the sample's offset there."""
    for n in range(piece.shape[0]):
        p = piece[n] + shift
        if p < 0 or p > x.shape[0] - 2:
            out[n, :] = 0.0
            continue
        h = sigma[n] - x[p]
        for j in range(out.shape[1]):
            c3, c2, c1 = c[0, p, j], c[1, p, j], c[2, p, j]
            Q1 = (3 * c3 * h + 2 * c2) * h + c1
            Q2 = 6 * c3 * h + 2 * c2
            out[n, j] = 6 * c3 * sd3[n] + 3 * Q2 * (sd[n] * sdd[n]) + Q1 * sddd[n]


@njit(cache=True, error_model="numpy")
def jerk_coefficients(x, c, m, piece, h, sd, sd3, sdd, sddd, K5):
    """Each jerk tangent's five coefficients K5 (5, N, nq) (see :func:`sample_tangents`)
    from the chain rule of q⃛ = 6 c₃ ṡ³ + 3 Q̃″ ṡ s̈ + Q̃′ s⃛ on the sample's piece."""
    for n in range(piece.shape[0]):
        a, hn = piece[n], h[n]
        delta = x[a + 1] - x[a]
        A3 = 6 * sd3[n] + 18 * hn * sd[n] * sdd[n] + 3 * hn * hn * sddd[n]
        A2 = 6 * sd[n] * sdd[n] + 2 * hn * sddd[n]
        A1 = sddd[n]
        Km = -2 * A3 / delta**2 + 3 * A2 / delta
        for j in range(c.shape[2]):
            c3, c2 = c[0, a, j], c[1, a, j]
            AH = 18 * c3 * sd[n] * sdd[n] + (6 * c3 * hn + 2 * c2) * sddd[n]
            K_delta = -(2 * c3 * A3 + c2 * A2) / delta - Km * m[a, j] / delta
            K5[0, n, j] = A3 / delta**2 - 2 * A2 / delta + A1
            K5[1, n, j] = A3 / delta**2 - A2 / delta
            K5[2, n, j] = Km / delta
            K5[3, n, j] = -AH - K_delta
            K5[4, n, j] = K_delta
