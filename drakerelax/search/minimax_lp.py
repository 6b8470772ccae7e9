"""The linear programs of one SLP step of :mod:`drakerelax.search.minimax`, on a
:class:`~drakerelax.search.linear_model.Model`: the epigraph LP of the max jerk by
constraint generation (kept warm across steps: :class:`ProximalLP` by DAQP, or
:class:`WarmLP` by HiGHS, ``minimax.lp_solver``), the smooth models of other costs,
and the clearance restoration LP of a colliding start.
"""

import math

import numpy as np
from scipy.optimize import minimize

from drakerelax.evaluation.costs import rms_joint_jerk
from drakerelax.search.linear_model import CLEARANCE_BAND, peaks
from drakerelax.search.proximal_lp import ProximalLP
from drakerelax.search.warm_lp import WarmLP, linprog

#: Keys of the LP's rows (WarmLP.start_from): a jerk row's is its signed sample index,
#: an off-grid row's this plus a code of (sample, joint, shift, sign), a fixed row's
#: its coefficients' bytes.
_ACROSS = 1 << 40


def _across_keys(rows, nq):
    """The keys of off-grid rows (E, 3) (sample, joint, shift), + then − sign: (2 E,)."""
    rows = np.asarray(rows, np.int64)
    code = ((rows[:, 0] * nq + rows[:, 1]) * 8 + (rows[:, 2] + 4)) * 2 + _ACROSS
    return np.concatenate([code, code + 1])


def step_constraints(space, law, model, current, delta):
    """Bounds and all inequality rows (parameter sets and linearised limits)."""
    lo, hi, A, b = space.constraints(current.u, law, delta)
    lo[model.frozen], hi[model.frozen] = 0.0, 0.0
    for Lm, v, (_, _, low, high) in zip(model.L, model.l0, model.limits):
        if v.size:
            upper, lower = np.isfinite(high), np.isfinite(low)
            A = np.vstack([A, Lm[upper], -Lm[lower]])
            # A row already broken (an infeasible start) asks only not to get worse.
            b = np.concatenate([b, np.maximum(high - v, 0)[upper], np.maximum(v - low, 0)[lower]])
    # Rows that no step within the bounds can reach are left out: most of the polygon
    # rows of the tilt disks while the trust region is small (the LPs stay a third smaller).
    reach = np.abs(A) @ np.maximum(np.abs(lo), np.abs(hi))
    keep = reach > b
    return lo, hi, A[keep], b[keep]


class EpigraphLP:
    """min t s.t. ±(j0 + J d) ≤ t and the step's rows, by constraint generation (the
    jerk samples' time-local peaks, and the jerk on neighbouring pieces of
    ``model.across``, each added where the step would push it above t).

    The LP is kept (:class:`ProximalLP` or :class:`WarmLP`) while the linearisation and
    the fixed rows stay the same: the generation rounds add rows to it, and a rejected
    step's smaller trust region only changes its bounds, so the solver goes on from its
    last active set (basis). The jerk rows
    near binding at the last solution seed the next linearisation's LP."""

    def __init__(self, settings, nq):
        self.settings, self.nq = settings, nq
        self.rows = None  # jerk rows that bound the last LP: they seed the next
        self._lp = None  # (model, A, b, the LP, its jerk rows) of the last step
        self._basis = None  # the last solve's basis: the next linearisation's LP starts there
        #: LP solves (each constraint-generation round is one).
        self.solves = 0

    def bound_across(self):
        """(sample, joint, shift) of the off-grid rows that bound the last LP: the next
        linearisation computes them too (``analytic_model(keep_across=)``), so its LP
        can start from this one's active set."""
        if self._basis is None:
            return None
        codes = np.array(
            [k for k in self._basis[1] if isinstance(k, int) and k >= _ACROSS], np.int64
        )
        rest = (codes - _ACROSS) >> 1
        shift, rest = rest % 8 - 4, rest // 8
        return np.column_stack([rest // self.nq, rest % self.nq, shift]).astype(np.int64)

    def reset(self):
        self.rows, self._lp = None, None

    def step(self, model, lo, hi, A, b):
        """(d, predicted cost), or None when the LP has no solution."""
        settings, j0, J, nq = self.settings, model.j0, model.J, self.nq
        signed = np.concatenate([j0, -j0])

        def peak_rows(values, level):
            grid = values.reshape(2, -1, nq)
            return np.concatenate(
                [peaks(grid[0], grid[0] > level), j0.size + peaks(grid[1], grid[1] > level)]
            )

        rows = peak_rows(signed, (1 - settings.active_fraction) * np.max(signed))
        if self.rows is not None:
            rows = np.union1d(rows, self.rows).astype(int)
        lp, in_lp, in_across = self._lp_for(model, lo, hi, A, b)
        fresh = lp.rows == len(b)
        v, G = (
            model.across if model.across is not None else (np.zeros(0), np.zeros((0, J.shape[1])))
        )
        across = np.concatenate([v, -v])
        # An off-grid row's key: its sample, joint and piece shift, and its sign.
        across_rows = model.across_rows
        if across_rows is not None:
            across_keys = _across_keys(across_rows, nq)

        def add(new):
            new = np.setdiff1d(new, in_lp).astype(int)
            sign = np.where(new < j0.size, 1.0, -1.0)[:, None]
            lp.add_rows(
                np.hstack([sign * J[new % j0.size], -np.ones((new.size, 1))]),
                -signed[new],
                keys=new.tolist(),  # a jerk row's key: its signed sample index
            )
            return np.union1d(in_lp, new).astype(int)

        def add_across(new):
            new = np.setdiff1d(new, in_across).astype(int)
            sign = np.where(new < v.size, 1.0, -1.0)[:, None]
            lp.add_rows(
                np.hstack([sign * G[new % v.size], -np.ones((new.size, 1))]),
                -across[new],
                keys=None if across_rows is None else across_keys[new].tolist(),
            )
            return np.union1d(in_across, new).astype(int)

        def worst(values, level, count):
            above = np.flatnonzero(values > level)
            return above[np.argsort(-values[above])[:count]]

        carried = fresh and self._basis is not None
        if carried:
            # The rows that bound the last LP, where this model has them: the start's
            # active set (WarmLP.start_from) needs its rows present.
            bound = [k for k in self._basis[1] if isinstance(k, int)]
            rows = np.union1d(rows, [k for k in bound if k < _ACROSS]).astype(int)
        in_lp = add(rows)
        if across.size:
            level = (1 - settings.active_fraction) * np.max(signed)
            first = worst(across, level, settings.rows_per_round)
            if carried and across_rows is not None:
                kept = np.flatnonzero(np.isin(across_keys, [k for k in bound if k >= _ACROSS]))
                first = np.union1d(first, kept).astype(int)
            in_across = add_across(first)
        if carried:
            lp.start_from(self._basis)
        for _ in range(settings.max_rounds):
            x = lp.solve()
            self.solves += 1
            if x is None:
                self._lp = None
                return None
            d, t = x[:-1], x[-1]
            linear = j0 + J @ d
            model_signed = np.concatenate([linear, -linear])
            level = t * (1 + 1e-9) + 1e-12
            missing = peak_rows(model_signed, level)
            if across.size:
                linear_across = v + G @ d
                model_across = np.concatenate([linear_across, -linear_across])
            else:
                model_across = across
            missing_across = np.setdiff1d(
                worst(model_across, level, settings.rows_per_round), in_across
            )
            if missing.size == 0 and missing_across.size == 0:
                break
            # The worst missing peaks first, so the rounds stay few and small.
            order = np.argsort(-model_signed[missing])[: settings.rows_per_round]
            in_lp = add(missing[order])
            in_across = add_across(missing_across)
        # The last round's basis only (read into Python, ≈ 1.5 ms from HiGHS on case A's
        # LPs): it starts the next linearisation's LP. A failed solve above keeps the
        # basis of the last step that succeeded.
        self._basis = lp.basis()
        self._lp = (model, A, b, lp, in_lp, in_across)
        # Only the rows near binding seed the next linearisation's LP, so it stays small.
        self.rows = in_lp[model_signed[in_lp] >= (1 - settings.active_fraction) * t]
        predicted = float(np.max(np.abs(linear)))
        if across.size:
            predicted = max(predicted, float(np.max(model_across)))
        return d, predicted

    def _lp_for(self, model, lo, hi, A, b):
        """The kept LP and its jerk rows when ``model`` and the fixed rows are the last
        step's (with the new bounds), else a new LP holding the fixed rows."""
        bounds_lo, bounds_hi = np.append(lo, 0.0), np.append(hi, np.inf)
        if self._lp is not None:
            kept_model, kept_A, kept_b, lp, in_lp, in_across = self._lp
            if kept_model is model and np.array_equal(kept_A, A) and np.array_equal(kept_b, b):
                lp.set_bounds(bounds_lo, bounds_hi)
                return lp, in_lp, in_across
        n = model.J.shape[1]
        cost = np.zeros(n + 1)
        cost[-1] = 1.0
        if self.settings.lp_solver == "highs":
            lp = WarmLP(cost, bounds_lo, bounds_hi)
        else:
            lp = ProximalLP(cost, bounds_lo, bounds_hi, scale=np.max(np.abs(model.j0)))
        # A polygon side keeps its coefficients from step to step (its key); a limit
        # row's change with the linearisation.
        lp.add_rows(np.hstack([A, np.zeros((len(b), 1))]), b, keys=[row.tobytes() for row in A])
        return lp, np.zeros(0, int), np.zeros(0, int)


def smooth_step(cost, model, lo, hi, A, b, current):
    """A trust-region step of a smooth model: Gauss–Newton on the jerk samples for
    ``rms_joint_jerk``, the linear model of the cost otherwise."""
    j0, J = model.j0, model.J
    if cost is rms_joint_jerk:

        def mean_square(d):
            r = j0 + J @ d
            return r @ r / r.size, 2 * J.T @ r / r.size

        constraints = (
            [{"type": "ineq", "fun": lambda d: b - A @ d, "jac": lambda d: -A}] if len(b) else []
        )
        res = minimize(
            mean_square,
            np.zeros(J.shape[1]),
            jac=True,
            method="SLSQP",
            bounds=list(zip(lo, hi)),
            constraints=constraints,
        )
        scale = current.cost / math.sqrt(max(j0 @ j0 / j0.size, 1e-300))
        return res.x, scale * math.sqrt(max(mean_square(res.x)[0], 0.0))
    res = linprog(
        model.g,
        A_ub=A if len(b) else None,
        b_ub=b if len(b) else None,
        bounds=list(zip(lo, hi)),
        method="highs",
    )
    return (res.x, current.cost + model.g @ res.x) if res.status == 0 else None


def restoration_step(model, lo, hi, A, b):
    """A colliding path first: max s s.t. excess_k + C_k d ≥ s on the clearance rows
    (the other rows as usual, within the trust region), until it keeps the margin;
    the cost may rise on the way (steps are kept when they collide less)."""
    rows = [m for m, (kind, *_) in enumerate(model.limits) if kind == "clearance"]
    if not rows or not model.l0[rows[0]].size:
        return None
    C, excess = model.L[rows[0]], model.l0[rows[0]]
    n = C.shape[1]
    cost = np.zeros(n + 1)
    cost[-1] = -1.0
    A_ub = np.vstack(
        [np.hstack([-C, np.ones((len(excess), 1))]), np.hstack([A, np.zeros((len(b), 1))])]
    )
    b_ub = np.concatenate([excess, b])
    bounds = list(zip(lo, hi)) + [(None, CLEARANCE_BAND)]
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
    if res.status != 0:
        return None
    return res.x[:-1], None  # no cost prediction: an accepted step counts as good
