"""The trajectory builder linearised about one path: the exact directional derivatives of
the samples (q, q̇, q̈, q⃛ on the cost grid) along changes of the via configurations or of
the motion law, in forward mode.

Once per base path (:class:`PathLinearisation`): the dense joint samples and the tool
point's positional Jacobian there (robot/chain_kernel.py), the unit vectors of the
dense steps, the re-spline's knots, slopes and coefficients, and the factorisation of
its not-a-knot slope system. Along all directions at once (:mod:`tangent_kernels`):
the knot shift by a cumulative sum of the step tangents, the linearised re-spline
solved with that one factorisation, and the chain rule at the samples.

Where it differs from a difference quotient, and why: a sample's piece is fixed at the
base (its knot moves with the path, its σ does not), so the derivative is the one-sided
limit on the base's piece. A sample within a difference step of a knot changes piece
under the step, and there the third derivative jumps: a difference quotient across it
is no derivative of anything (tests/test_jacobian.py skips those rows and says so).
"""

import math
import threading

import numpy as np
from scipy.interpolate import CubicSpline

from drakerelax.errors import DrakeRelaxError
from drakerelax.trajectory.builder import Resolution, _dense_layout, law_values
from drakerelax.trajectory.knot_ends import break_times, knot_law

_WORK = threading.local()


def _work(shapes):
    """Work arrays of these shapes, kept per thread: the slope tangents' (knots, nq, K)
    alone are 7.5 MB on case A, and a fresh one cost its page faults (2 ms) per Jacobian."""
    kept = getattr(_WORK, "arrays", None)
    if kept is None or [a.shape for a in kept] != list(shapes):
        kept = _WORK.arrays = [np.empty(shape) for shape in shapes]
    return kept


def _position_jacobians(robot, Q):
    """Tool points (N, 3) and their positional Jacobians ∂p/∂q (N, 3, nq)."""
    Q = np.ascontiguousarray(Q, float)
    p = np.empty((Q.shape[0], 3))
    jac = np.empty((Q.shape[0], 3, Q.shape[1]))
    if robot._chain is None:  # not a serial chain: the plant, point by point
        from pydrake.multibody.tree import JacobianWrtVariable

        plant, W = robot.plant, robot.plant.world_frame()
        for i, q in enumerate(Q):
            plant.SetPositions(robot.context, q)
            p[i] = robot.tool_frame.CalcPoseInWorld(robot.context).translation()
            jac[i] = plant.CalcJacobianTranslationalVelocity(
                robot.context, JacobianWrtVariable.kQDot, robot.tool_frame, np.zeros(3), W, W
            )
        return p, jac
    from drakerelax.robot import chain_kernel
    from drakerelax.robot.chain import position_steps

    steps = robot.__dict__.get("_position_steps")
    if steps is None:
        steps = robot._position_steps = position_steps(robot._chain)
    chain_kernel.position_jacobians(*steps, Q, p, jac)
    return p, jac


class PathLinearisation:
    """The builder's derivatives about the path through ``via_q`` under ``motion_law``.

    Parameters
    ----------
    robot : Robot
    via_q : ndarray, shape (n, nq)
    motion_law : MotionLaw
    t : ndarray, shape (N,)
        The cost grid.
    sample_rate_hz : float
    resolution : Resolution, optional
    path : PPoly, optional
        The path's re-spline as the builder made it (its knots and coefficients are then
        taken instead of recomputed).
    law_grid : tuple of ndarray, optional
        ``law_values(motion_law, t)`` when already known (the evaluator keeps them).
    """

    def __init__(
        self,
        robot,
        via_q,
        motion_law,
        t,
        sample_rate_hz,
        resolution=None,
        path=None,
        law_grid=None,
    ):
        from drakerelax.trajectory import kernels

        resolution = resolution or Resolution()
        via_q = np.asarray(via_q, float)
        n, nq = via_q.shape
        duration = motion_law.duration
        per_segment = max(2, math.ceil(sample_rate_hz * duration / (n - 1)))
        per_segment *= resolution.arc_length
        self.M = np.ascontiguousarray(_dense_layout(n, per_segment))
        q_dense = self.M @ via_q
        p, self.Jp = _position_jacobians(robot, q_dense)
        steps = np.diff(p, axis=0)
        norms = np.linalg.norm(steps, axis=1)
        if not np.all(norms > 0):
            raise DrakeRelaxError("path: the tool point stands still; no derivative")
        self.e = np.ascontiguousarray(steps / norms[:, None])
        arc = np.concatenate([[0.0], np.cumsum(norms)])
        self.length = float(arc[-1])
        self.sigma = arc / self.length
        D = q_dense.shape[0]
        knots = np.arange(0, D, resolution.respline)
        if knots[-1] != D - 1:
            knots = np.append(knots, D - 1)
        self.knots = knots.astype(np.int64)
        #: The knot of each via-point (all are dense points, and knots when respline is 1).
        self.via_knots = np.searchsorted(knots, np.arange(n) * per_segment)
        x = np.ascontiguousarray(self.sigma[knots])
        x[-1] = 1.0
        y = np.ascontiguousarray(q_dense[knots])
        if x.size < 4:
            raise DrakeRelaxError("path: too few re-spline knots for the linearisation")
        if path is not None and path.x.shape == x.shape:  # the evaluation's own re-spline
            x, c = np.ascontiguousarray(path.x), np.ascontiguousarray(path.c)
        else:
            c = np.empty((1, 4, x.size - 1, nq))
            kernels.not_a_knot(x[None], y[None], c)
            c = np.ascontiguousarray(c[0])
        self.x, self.y, self.c = x, y, c
        h = np.diff(x)[:, None]
        c3, c2, c1 = self.c[0], self.c[1], self.c[2]
        last = (3 * c3[-1] * h[-1] + 2 * c2[-1]) * h[-1] + c1[-1]
        self.s = np.ascontiguousarray(np.vstack([c1, last]))
        self.m = np.ascontiguousarray(np.diff(y, axis=0) / h)
        m = x.size
        self.factors = (np.empty(m), np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m, np.bool_))
        from drakerelax.trajectory import tangent_kernels

        if not tangent_kernels.factor(x, *self.factors):
            raise DrakeRelaxError("path: the re-spline's system is singular")
        self._prepare_columns()
        self.set_law(motion_law, t, law_grid)

    def _prepare_columns(self):
        """What the column kernel needs that no direction changes (see its docstring)."""
        from drakerelax.trajectory import tangent_kernels

        self.G = np.empty((self.e.shape[0], self.Jp.shape[2]))
        self.Gp = np.empty_like(self.G)
        tangent_kernels.step_gradients(self.Jp, self.e, self.G, self.Gp)
        x, s, m = self.x, self.s, self.m
        h = np.diff(x)
        h0, h1 = h[:-1, None], h[1:, None]  # h[a-1], h[a] of the interior rows a
        alpha = 3 * m[1:] - 2 * s[1:-1] - s[2:]
        beta = 3 * m[:-1] - s[:-2] - 2 * s[1:-1]
        PQ = np.zeros((2,) + s.shape)
        PQ[0, 1:-1] = alpha - 3 * h1 * m[:-1] / h0
        PQ[1, 1:-1] = beta - 3 * h0 * m[1:] / h1
        self.PQ = PQ
        # The value part: per via-point, its dense weights' chord slopes, solved once.
        dw = np.diff(self.M[self.knots].T, axis=1) / h  # (n, mk - 1): δm per unit dq
        rho = np.zeros((x.size, dw.shape[0]))
        rho[1:-1] = 3 * (h1 * dw[:, :-1].T + h0 * dw[:, 1:].T)
        g0, g1, D0 = h[0], h[1], h[0] + h[1]
        rho[0] = ((g0 + 2 * D0) * g1 * dw[:, 0] + g0 * g0 * dw[:, 1]) / D0
        e0, e1 = h[-2], h[-1]
        De = e0 + e1
        rho[-1] = (e1 * e1 * dw[:, -2] + (2 * De + e1) * e0 * dw[:, -1]) / De
        rho = np.ascontiguousarray(rho)
        tangent_kernels.solve(*self.factors, rho)
        self.ZT = rho

    def _prepare_samples(self):
        """Each jerk tangent's five coefficients (the column kernel's K5)."""
        from drakerelax.trajectory import tangent_kernels

        _, sd, _, sd3, sdd, sddd = self.law
        K5 = np.empty((5, self.piece.size, self.c.shape[2]))
        x, c, m = self.x, self.c, self.m
        tangent_kernels.jerk_coefficients(x, c, m, self.piece, self.h, sd, sd3, sdd, sddd, K5)
        self.K5 = K5

    def set_law(self, motion_law, t, law_grid=None):
        """The samples' pieces and the law's values on the grid ``t`` (``law_grid`` when
        known), at the knots' times and beside the law's breaks (``row_t``: the grid,
        the knots, the breaks; rows may stand at any)."""
        self.t, self.motion_law = t, motion_law
        self.law = law_grid or law_values(motion_law, t)  # s, ṡ, ṡ², ṡ³, s̈, s⃛
        self.knot_t, (s, sd, sdd, sddd) = knot_law(motion_law, self.x)
        self.break_t = break_times(motion_law)
        self.row_t = np.concatenate([t, self.knot_t, self.break_t])
        at_breaks = law_values(motion_law, self.break_t)
        off_grid = [
            np.concatenate([a, b]) for a, b in zip((s, sd, sd**2, sd**3, sdd, sddd), at_breaks)
        ]
        self.row_law = tuple(np.concatenate([a, b]) for a, b in zip(self.law, off_grid))
        # Each row time's own piece: the grid's samples', and the breaks' sides'.
        sigma = np.clip(self.row_law[0], 0.0, 1.0)
        piece = np.clip(np.searchsorted(self.x, sigma, "right") - 1, 0, self.x.size - 2)
        self.piece, self.break_piece = piece[: t.size], piece[t.size + self.x.size :]
        self.h = sigma[: t.size] - self.x[self.piece]
        self._prepare_samples()

    def via_tangents(self, via, dq, rows, other=None):
        """Jerk tangents (N, nq, K) and the tangents of ``rows`` (R, K) along K directions,
        direction k moving via configuration ``via[k]`` by ``dq[k]`` (nq,): the
        directions last, as the LP takes them (a row of the Jacobian per sample).

        ``rows`` (R, 3) holds (sample, joint, order) with order 0, 1, 2 for q, q̇, q̈;
        ``other`` (E, 4) rows on another piece (:meth:`across_knots`; ``knot_rows`` and
        ``break_rows`` of trajectory/knot_ends.py), after them; a row's sample indexes
        ``row_t`` (past the grid: a knot's time, or a break's side)."""
        from drakerelax.trajectory import tangent_kernels

        via = np.ascontiguousarray(via, np.int64)
        dqT = np.ascontiguousarray(np.reshape(dq, (via.size, -1)).T, float)
        K, N, nq = via.size, self.t.size, self.y.shape[1]
        rows = np.reshape(np.asarray(rows, np.int64), (-1, 3))
        rows = np.column_stack([rows, self.piece[rows[:, 0]]])
        if other is not None:
            rows = np.vstack([rows, other])
        rows = np.ascontiguousarray(rows, np.int64)
        rows_h = np.clip(self.row_law[0][rows[:, 0]], 0.0, 1.0) - self.x[rows[:, 3]]
        rows_dt = self._knot_time_factors(rows, rows_h)
        C = np.empty((len(rows), 6))
        tangent_kernels.row_coefficients(
            self.x, self.s, self.m, self.c, rows, rows_h, rows_dt, self.row_law[1:], C
        )
        mk, D = self.x.size, self.M.shape[0]
        dx, dw, ds, Mv = _work(((mk, K), (mk - 1, K), (mk, nq, K), (D, K)))
        tangent_kernels.knot_tangents(
            self.M,
            via,
            dqT,
            self.G,
            self.Gp,
            self.sigma,
            self.length,
            self.knots,
            self.x,
            self.s,
            self.m,
            self.PQ,
            self.ZT,
            self.factors,
            dx,
            dw,
            ds,
            Mv,
        )
        jerk, out = np.empty((N, nq, K)), np.empty((len(rows), K))
        tangent_kernels.sample_tangents(
            self.M, via, dqT, self.knots, dx, dw, ds, self.piece, self.K5, rows, C, jerk, out
        )
        return jerk, out

    def _knot_time_factors(self, rows, h):
        """q⁗ / ṡ of the rows at a moving knot (order 4 and 5; 0 for the others): the
        jerk's rate of change along its piece, per unit knot shift δx (the knot's time
        moves by δx / ṡ). On a piece q⃛ = 6 c₃ ṡ³ + 3 Q₂ ṡ s̈ + Q₁ s⃛, with Q₁ = Q̃′,
        Q₂ = Q̃″ at offset h, so q⁗ = 36 c₃ ṡ² s̈ + 3 Q₂ s̈² + 4 Q₂ ṡ s⃛ (the law's s⁗ is
        0 on its cubic pieces). Where the law rests (the path's ends, pinned) it is 0."""
        factors = np.zeros(len(rows))
        at_knot = np.flatnonzero(rows[:, 2] >= 4)
        if at_knot.size:
            n, j, a = rows[at_knot, 0], rows[at_knot, 1], rows[at_knot, 3]
            _, sd, sd2, _, sdd, sddd = (v[n] for v in self.row_law)
            c3, c2 = self.c[0][a, j], self.c[1][a, j]
            q2 = 6 * c3 * h[at_knot] + 2 * c2
            q4 = 36 * c3 * sd2 * sdd + 3 * q2 * sdd**2 + 4 * q2 * sd * sddd
            moving = sd > 1e-9
            factors[at_knot[moving]] = q4[moving] / sd[moving]
        return factors

    def across_knots(self, level, keep=None):
        """The jerk of every sample on the pieces next to its own, where it reaches
        ``level`` in magnitude, and of the (sample, joint, shift) rows ``keep`` (E', 3),
        shift ±1 the piece's offset from the sample's own (rows that bound the last LP,
        whatever their value now): (rows (E, 4) as :meth:`via_tangents` takes them,
        values (E,)).

        The re-spline's third derivative jumps at every knot (most at the via-points,
        where the joint spline's own does, and where the law is slow near the ends), so
        a sample takes the next piece's jerk as a knot moves past it, and the exact
        derivative is that of its own piece only; the LP bounds the neighbours' too."""
        from drakerelax.trajectory import tangent_kernels

        _, sd, _, sd3, sdd, sddd = self.law
        sigma = np.clip(self.law[0], 0.0, 1.0)
        rows, values = [], []
        every = np.empty((sigma.size, self.c.shape[2]))
        for shift in (-1, 1):
            p = self.piece + shift
            ok = (p >= 0) & (p <= self.x.size - 2)
            n = np.flatnonzero(ok)
            p = p[ok]
            tangent_kernels.neighbour_jerk(
                self.c, self.x, sigma, self.piece, shift, sd, sd3, sdd, sddd, every
            )
            jerk = every[n]
            selected = np.abs(jerk) >= level
            if keep is not None and len(keep):
                ks, kj, kshift = np.asarray(keep, np.int64).T
                mine = (kshift == shift) & (ks < sigma.size)  # grid samples (not knots)
                where = np.full(sigma.size, -1)
                where[n] = np.arange(n.size)
                at = where[ks[mine]]
                ok_keep = at >= 0
                selected[at[ok_keep], kj[mine][ok_keep]] = True
            r, j = np.nonzero(selected)
            rows.append(np.column_stack([n[r], j, np.full(r.size, 3), p[r]]))
            values.append(jerk[r, j])
        return np.vstack(rows).astype(np.int64), np.concatenate(values)

    def own_piece(self, samples):
        """The piece a row's sample is on: its own for a grid sample or a break's side,
        the one starting at the knot for a knot's time."""
        samples = np.asarray(samples, np.int64)
        N, m = self.t.size, self.x.size
        at_break = samples >= N + m
        own = np.where(samples < N, self.piece[np.minimum(samples, N - 1)], samples - N)
        own[at_break] = self.break_piece[samples[at_break] - N - m]
        return own

    def path_derivatives(self):
        """Q', Q'', Q''' of the re-spline at the samples, each (N, nq)."""
        c3, c2, c1 = (self.c[k][self.piece] for k in range(3))
        h = self.h[:, None]
        return (3 * c3 * h + 2 * c2) * h + c1, 6 * c3 * h + 2 * c2, 6 * c3

    def law_tangents(self, dlaw, rows, other=None):
        """Tangents of the jerk (K, N, nq) and of ``rows`` (K, R) along K changes of the
        law, each given as (δs, δṡ, δs̈, δs⃛) at ``row_t`` (the grid, then the knots'
        times), shape (K, 4, N + m); the path is fixed (the samples move along it).
        ``other`` as for :meth:`via_tangents`."""
        Q1, Q2, Q3 = self.path_derivatives()
        N = self.t.size
        _, sd, sd2, _, sdd, sddd = self.law
        ds, dsd, dsdd, dsddd = (dlaw[:, k, :N, None] for k in range(4))
        # The jerk's chain rule differentiated (the fourth path derivative is 0 on a piece).
        c1, c2, c11, c3 = sd[:, None], sd2[:, None], sdd[:, None], sddd[:, None]
        jerk = (
            3 * Q3 * (c2 * dsd + ds * c1 * c11)
            + 3 * Q2 * (dsd * c11 + c1 * dsdd)
            + Q2 * ds * c3
            + Q1 * dsddd
        )
        rows = np.reshape(np.asarray(rows, int), (-1, 3))
        rows = np.column_stack([rows, self.piece[rows[:, 0]]])
        if other is not None:
            rows = np.vstack([rows, other])
        n, j, order, p = rows.T
        h = np.clip(self.row_law[0][n], 0.0, 1.0) - self.x[p]
        c3, c2, c1 = self.c[0][p, j], self.c[1][p, j], self.c[2][p, j]
        q1, q2, q3 = (3 * c3 * h + 2 * c2) * h + c1, 6 * c3 * h + 2 * c2, 6 * c3
        ds, dsd, dsdd, dsddd = (dlaw[:, k, n] for k in range(4))
        _, sd, sd2, _, sdd, sddd = (v[n] for v in self.row_law)
        by_order = [
            q1 * ds,
            q2 * ds * sd + q1 * dsd,
            q3 * ds * sd2 + 2 * q2 * sd * dsd + q2 * ds * sdd + q1 * dsdd,
            3 * q3 * (sd2 * dsd + ds * sd * sdd)
            + 3 * q2 * (dsd * sdd + sd * dsdd)
            + q2 * ds * sddd
            + q1 * dsddd,
        ]
        if not len(order):
            return jerk, np.zeros((len(dlaw), 0))
        out = np.choose(np.minimum(order, 3), by_order)
        # A row at a moving knot: the knot stays (the path is fixed), its time moves by
        # -δs / ṡ as the law changes there (see _knot_time_factors).
        out -= self._knot_time_factors(rows, h) * ds
        return jerk, out


def node_law_tangents(law, t):
    """(δs, δṡ, δs̈, δs⃛) on the grid ``t`` per interior node value of a ``nodes`` law,
    shape (nodes - 2, 4, N): the law's clamped spline is linear in its values."""
    basis = np.eye(law.values.size)[:, 1:-1]
    rest = np.zeros(basis.shape[1])
    spline = CubicSpline(law.times, basis, bc_type=((1, rest), (1, rest)), axis=0)
    tc = np.clip(t, 0.0, law.duration)
    return np.stack([spline(tc, k) for k in range(4)], axis=1).transpose(2, 1, 0)
