"""The jerk at the re-spline's knots, from each side: what the cost grid does not see.

The joint path is re-splined over σ at every dense sample (trajectory/builder.py), so
on case A its 2,500 pieces last ≈ 3 ms each under the law, less than the 4 ms of the
250 Hz cost grid: some pieces hold no sample at all. The third derivative of a cubic
spline jumps at every knot, and a search that moves the path with exact derivatives
finds that a jerk peak put inside such a piece costs nothing on the grid: case A's
minimax once reported 0.201 rad/s³ for a trajectory whose jerk, sampled at 20 kHz,
reached 0.384, next to via-point 5. On a piece the jerk is smooth and the pieces are
short, so its values at both ends of every piece bound it (with the grid samples) to
well under 1 %; :func:`knot_end_jerk` gives them. Where the law's own third derivative
jumps (its nodes), the jerk has a value from each side, and the grid sees one:
:func:`break_times`. Minimax minimises the max of all these with the grid's
(search/minimax.py). The cost keeps its definition (DESIGN.md: the max over
the sample grid), so the rubber band, which never sees these values, is unchanged.
"""

import numpy as np

#: Samples of s(t) the knot times are interpolated from (then one Newton step).
_TABLE = 8193


def knot_times(motion_law, x):
    """t_k with s(t_k) = x_k for knots ``x`` in [0, 1] (the first 0, the last T).

    Interpolated in a table of s(t) and refined by one Newton step: the law's own
    bisection (``MotionLaw.time_at``, 60 halvings) cost 20 ms for case A's 2,500
    knots, as much as the rest of an evaluation. The time's error (≈ 1e-9 s) moves a
    knot's jerk by q⁗·δt, far below the cost's round-off."""
    table = motion_law.__dict__.get("_s_table")
    if table is None:
        t = np.linspace(0.0, motion_law.duration, _TABLE)
        table = motion_law._s_table = (t, np.maximum.accumulate(motion_law.evaluate(t)[0]))
    x = np.clip(np.asarray(x, float), 0.0, 1.0)
    times = np.interp(x, table[1], table[0])
    s, sd = motion_law.evaluate(times)[:2]
    moving = sd > 1e-6  # at rest (the ends) a Newton step would fly off
    times[moving] -= (s[moving] - x[moving]) / sd[moving]
    times = np.clip(times, 0.0, motion_law.duration)
    times[x <= 0.0], times[x >= 1.0] = 0.0, motion_law.duration  # the path's ends
    return times


def knot_law(motion_law, x):
    """(:func:`knot_times` of the knots ``x``, the law's s, ṡ, s̈, s⃛ there), read-only;
    the last few paths' kept on the law (by the knot array itself): the acceptance test's
    :func:`max_jerk_off_grid` and the Jacobian at the same path both ask."""
    kept = motion_law.__dict__.setdefault("_knot_law", [])
    for known, value in kept:
        if known is x:
            return value
    times = knot_times(motion_law, x)
    value = (times, tuple(np.ascontiguousarray(v, float) for v in motion_law.evaluate(times)))
    for array in (value[0],) + value[1]:
        array.flags.writeable = False
    kept.insert(0, (x, value))
    del kept[_KEPT:]
    return value


#: Paths whose knot times :func:`knot_law` keeps per law.
_KEPT = 4


def piece_jerk(c3, c2, c1, h, sd, sd3, sdd, sddd):
    """q⃛ on a re-spline piece of coefficients c₃, c₂, c₁ at offset h from its knot,
    under the law's ṡ, ṡ³, s̈, s⃛ there: 6 c₃ ṡ³ + 3 Q̃″ ṡ s̈ + Q̃′ s⃛ (broadcast)."""
    q1, q2 = (3 * c3 * h + 2 * c2) * h + c1, 6 * c3 * h + 2 * c2
    return 6 * c3 * sd3 + 3 * q2 * sd * sdd + q1 * sddd


#: The knots of each side, by piece a (which spans knots a and a + 1): the left piece's
#: value is at its end knot a + 1, the right piece's at its start knot a.
SIDES = ((0, -1, slice(1, None)), (1, 0, slice(0, -1)))


def side_jerk(c, x, sigma, sd, sd3, sdd, sddd):
    """The jerk of every piece at its end knot and at its start knot, (2, m − 1, nq), from
    the re-spline's coefficients ``c`` (4, m − 1, nq) and knots ``x`` (m,), and, at each
    knot's time (m, 1), σ and the law's ṡ, ṡ³, s̈, s⃛ (:data:`SIDES`)."""
    c3, c2, c1 = c[0], c[1], c[2]
    out = np.empty((2,) + c3.shape)
    for side, _, knots in SIDES:
        h = sigma[knots] - x[:-1, None]
        out[side] = piece_jerk(c3, c2, c1, h, sd[knots], sd3[knots], sdd[knots], sddd[knots])
    return out


def knot_sides(motion_law, x, c):
    """:func:`side_jerk` of the re-spline (knots ``x``, coefficients ``c``) under
    ``motion_law``, kept as :func:`knot_law` keeps the knot times (read-only)."""
    kept = motion_law.__dict__.setdefault("_knot_sides", [])
    for known_x, known_c, value in kept:
        if known_x is x and known_c is c:
            return value
    _, law = knot_law(motion_law, x)
    s, sd, sdd, sddd = (v[:, None] for v in law)
    value = side_jerk(c, x, np.clip(s, 0.0, 1.0), sd, sd**3, sdd, sddd)
    value.flags.writeable = False
    kept.insert(0, (x, c, value))
    del kept[_KEPT:]
    return value


def knot_end_jerk(trajectory):
    """The jerk at every knot's time on the piece before it and the piece after it,
    (2, m, nq): [0] the left piece's (NaN at the first knot), [1] the right's (NaN at
    the last)."""
    path = trajectory._path
    x, c = path.x, path.c
    m, nq = x.size, c.shape[2]
    jerk = knot_sides(trajectory.motion_law, x, c)
    out = np.full((2, m, nq), np.nan)
    for side, _, knots in SIDES:
        out[side, knots] = jerk[side]
    return out


def break_times(motion_law):
    """Just before and just after each of the law's breaks (``MotionLaw.breaks``, where
    s⃛ jumps), (2 b,): the jerk there from each side. The offset, 1e-9 of the duration,
    changes s, ṡ, s̈ by nothing the cost can see, and s⃛ is constant on each side."""
    b = np.asarray(motion_law.breaks, float)
    epsilon = 1e-9 * motion_law.duration
    return np.concatenate([b - epsilon, b + epsilon])


def off_grid_values(trajectory, index=None):
    """Every jerk value of :func:`max_jerk_off_grid`, flat and in a fixed order for a
    path of the same shape (side, knot, joint as :func:`knot_end_jerk`; then break
    side, joint), or those at ``index`` only: what a finite difference of two paths
    compares. The ends' missing sides count 0."""
    path, law = trajectory._path, trajectory.motion_law
    m, nq = path.x.size, path.c.shape[2]
    t = break_times(law)
    if index is None:
        knots = np.nan_to_num(knot_end_jerk(trajectory), nan=0.0).ravel()
        return np.concatenate([knots, trajectory.evaluate(t)[3].ravel()]) if t.size else knots
    index = np.asarray(index, np.int64)
    out = np.zeros(index.size)
    at_knot = index < 2 * m * nq
    f = index[at_knot]
    side, k, j = f // (m * nq), (f // nq) % m, f % nq
    piece = k - 1 + side  # the left piece ends at the knot, the right one starts there
    ok = (piece >= 0) & (piece <= m - 2)
    if ok.any():
        k, j, piece = k[ok], j[ok], piece[ok]
        s, sd, sdd, sddd = law.evaluate(knot_times(law, path.x[k]))
        h = np.clip(s, 0.0, 1.0) - path.x[piece]
        c = path.c[:, piece, j]
        values = piece_jerk(c[0], c[1], c[2], h, sd, sd**3, sdd, sddd)
        out[np.flatnonzero(at_knot)[ok]] = values
    g = index[~at_knot] - 2 * m * nq
    if g.size:
        needed, where = np.unique(g // nq, return_inverse=True)
        out[~at_knot] = trajectory.evaluate(t[needed])[3][where, g % nq]
    return out


def max_jerk_off_grid(trajectory):
    """max |q⃛| where the cost grid may not look (rad/s³): both sides of every knot of
    the re-spline, and both sides of every break of the law."""
    return float(np.max(np.abs(off_grid_values(trajectory))))


def knot_rows(linear, level, keep=None):
    """The LP's rows at every knot's time on the pieces before and after it, from a
    :class:`~drakerelax.trajectory.tangents.PathLinearisation` ``linear``: where the
    jerk reaches ``level`` in magnitude, and the (sample, joint, shift) rows ``keep``
    past the grid. (rows (E, 4) for ``via_tangents``, values (E,)); a row's sample is
    the grid's size plus the knot's index, its order 4 (the piece's start) or 5 (end)."""
    N, m = linear.t.size, linear.x.size
    sides = knot_sides(linear.motion_law, linear.x, linear.c)
    rows, values = [], []
    for side, shift, _ in SIDES:
        jerk = sides[side]  # by piece a: at knot a + 1 (left side), a (right)
        selected = np.abs(jerk) >= level
        if keep is not None and len(keep):
            ks, kj, kshift = np.asarray(keep, np.int64).T
            mine = (kshift == shift) & (ks >= N) & (ks < N + m)
            selected[ks[mine] - N + shift, kj[mine]] = True  # row = piece
        p, j = np.nonzero(selected)
        k = p - shift  # the knot
        order = 5 if shift == -1 else 4  # the piece's end or start, moving with it
        rows.append(np.column_stack([N + k, j, np.full(p.size, order), p]))
        values.append(jerk[p, j])
    return np.vstack(rows).astype(np.int64), np.concatenate(values)


def break_rows(linear, level, keep=None, reach=2):
    """The jerk just before and after each of the law's breaks, on its own piece and
    the ``reach`` pieces on each side, where it reaches ``level`` in magnitude, or
    kept (``keep`` as for :func:`knot_rows`): (rows (E, 4), values (E,)).

    The neighbours because a knot that moves past a break carries its piece over
    it: the jerk at the knot then takes the law's s⃛ of the other side, a jump no
    derivative sees; the piece's value beside the break, on that side, is the value
    it jumps to."""
    first = linear.t.size + linear.x.size
    n = first + np.arange(linear.break_t.size)
    _, sd, _, sd3, sdd, sddd = (v[n, None] for v in linear.row_law)
    sigma = np.clip(linear.row_law[0][n], 0.0, 1.0)[:, None]
    # Every shift at once, (shift, break side, joint) in that order.
    p = linear.break_piece[None, :] + np.arange(-reach, reach + 1)[:, None]
    ok = (p >= 0) & (p <= linear.x.size - 2)
    p = np.clip(p, 0, linear.x.size - 2)
    h = sigma[None] - linear.x[p][..., None]
    c3, c2, c1 = linear.c[0][p], linear.c[1][p], linear.c[2][p]
    jerk = piece_jerk(c3, c2, c1, h, sd, sd3, sdd, sddd)
    selected = np.abs(jerk) >= level
    if keep is not None and len(keep):
        ks, kj, kshift = np.asarray(keep, np.int64).T
        mine = (ks >= first) & (np.abs(kshift) <= reach)
        selected[kshift[mine] + reach, ks[mine] - first, kj[mine]] = True
    selected &= ok[..., None]
    shift, r, j = np.nonzero(selected)
    rows = np.column_stack([n[r], j, np.full(r.size, 3), p[shift, r]])
    return rows.astype(np.int64), jerk[shift, r, j]
