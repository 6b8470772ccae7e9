"""``minimax``: sequential linear programming over all via-volume coordinates (and the law).

The rubber band moves one coordinate at a time and stalls on the max-jerk cost, whose
maximum switches between samples and joints as the path moves (a non-smooth function of
u); on the C-arm case, escaping the wrist's near-singular passage needs several
via-points tilted together. This method linearises the *individual* jerk samples
instead of their maximum and solves, at each iteration, the epigraph LP

    minimise t  over (d, t)
    subject to  |q⃛_k + J_k d| ≤ t             the jerk samples (k, joint)
                lo ≤ x_k + X_k d ≤ hi          near-active q, q̇, q̈ limit samples
                the volume parameter sets       box + inner polygon of every disk/ball
                monotone law nodes              (when the law is optimised jointly)
                |d| ≤ Δ                         trust region, d scaled by coordinate range

with forward-difference Jacobians: one column per free coordinate, each changing one
via-point (one IK) or one law node (no IK). scipy's HiGHS solves the LPs. Constraint
generation keeps them small: the LP starts from the time-local peaks of the signed
jerk within ``active_fraction`` of the maximum (and the rows that bound the previous
LP), then adds every peak the step would push above t and solves again, so the result
is the LP over all samples. A step is kept only when the *true* re-evaluated cost drops
and the candidate keeps the limits (when the start did); Δ grows after a good step at
the box's edge and shrinks after a bad one (a rejected step re-uses the Jacobian, so it
costs one evaluation).

Honest stopping figures. Below about 1 % the max-jerk cost is noisy in the parameters:
its arg-max jumps between samples, and the IK tolerance and the dense arc-length
re-spline perturb single samples, so a step of 0.05 % of a range can move it ≈ 1 % near
the optimum. The method therefore never differences the cost, only each jerk *sample*,
which is far smoother; on the case study a step of 0.1 % of a range (``fd_step``) gave
better Jacobians than 0.5 %. The acceptance test always uses the true cost, so Jacobian
noise costs rejected steps, never a wrong answer. The trust-region floor (1e-4, ten
times below the FD step) and the gain floor (0.1 % over 6 iterations) stop the search
where the model is noise-dominated and the true cost can no longer rank the steps.
Before it stops on a collapsed trust region, it re-linearises (``recoveries``, default 2)
with the FD step divided by 4 each time, from the initial trust region: the SLP ends in
different local optima for small changes of its linearisation (on case A with the
closed-form IK, 0.39 / 0.26 / 0.24 rad/s³ for no recovery at Δ₀ = 0.05 / Δ₀ = 0.02 /
Δ₀ = 0.02 with two recoveries; measured, see benchmarks/README.md), and a second
linearisation often finds a way on.

Costs other than ``max_joint_jerk`` get a smooth model on the same Jacobian, and the
run says so in its notes: Gauss–Newton steps (SLSQP) for ``rms_joint_jerk``, linear
trust-region steps (LP) on the cost gradient for any other callable.
"""

import functools
import math

import numpy as np
from scipy.optimize import linprog, minimize

from drakerelax.errors import DrakeRelaxError, StopReason
from drakerelax.evaluation.costs import max_joint_jerk, rms_joint_jerk
from drakerelax.motion import Nodes, nodes_from
from drakerelax.scenario.schema import MinimaxSettings
from drakerelax.search.core import Run, Stop, frees_clearance
from drakerelax.search.parameter_sets import StepSpace
from drakerelax.search.warm_lp import WarmLP


def _limit_rows(evaluation, robot, fraction):
    """(kind, flat index, lower, upper) of the limit samples near their bounds."""
    s = evaluation.samples
    span = robot.position_upper - robot.position_lower
    lower, upper = robot.position_lower, robot.position_upper
    near = [
        ("q", lower, upper, (s.q < lower + fraction * span) | (s.q > upper - fraction * span)),
        (
            "qd",
            -robot.velocity_limits,
            robot.velocity_limits,
            np.abs(s.qd) > (1 - fraction) * robot.velocity_limits,
        ),
        (
            "qdd",
            -robot.acceleration_limits,
            robot.acceleration_limits,
            np.abs(s.qdd) > (1 - fraction) * robot.acceleration_limits,
        ),
    ]
    rows = []
    for kind, low, high, mask in near:
        flat = np.flatnonzero(mask.ravel())
        joint = flat % s.q.shape[1]
        rows.append((kind, flat, low[joint], high[joint]))
    if evaluation.clearance is not None:
        # Clearance intervals within CLEARANCE_BAND of their margin: excess + J d ≥ 0.
        flat = np.flatnonzero(evaluation.clearance < CLEARANCE_BAND)
        rows.append(("clearance", flat, np.zeros(flat.size), np.full(flat.size, np.inf)))
    return rows


#: Clearance intervals whose excess over the margin is below this (m) get LP rows.
CLEARANCE_BAND = 0.05


def _values(evaluation, limits):
    """All jerk samples (flat) and the selected limit samples of an evaluation."""
    s = evaluation.samples

    def values(kind, flat):
        if kind == "clearance":
            return evaluation.clearance[flat]
        return getattr(s, kind).ravel()[flat]

    return s.qddd.ravel().copy(), [values(kind, flat) for kind, flat, _, _ in limits]


def _peaks(values, mask):
    """Flat indices (into the (N, nq) grid) of the samples in ``mask`` that are local
    maxima in time of ``values``: neighbouring samples of one joint are nearly the same
    LP row, so the peaks carry the constraint at a fraction of the rows."""
    padded = np.pad(values, ((1, 1), (0, 0)), constant_values=-np.inf)
    peak = (values >= padded[:-2]) & (values >= padded[2:]) & mask
    return np.flatnonzero(peak.ravel())


class _Model:
    """The linearisation at one evaluation: jerk and limit samples and their Jacobians."""

    def __init__(self, limits, j0, l0, J, L, g, frozen):
        self.limits, self.j0, self.l0, self.J, self.L, self.g = limits, j0, l0, J, L, g
        self.frozen = frozen


class _Minimax:
    """One SLP run; see the module docstring."""

    def __init__(self, evaluator, run, settings, space, law):
        self.evaluator, self.run, self.settings = evaluator, run, settings
        self.space, self.law = space, law
        self.first_evaluation = evaluator.evaluations
        self.rows = None  # jerk rows that bound the last LP: they seed the next
        self._lp = None  # (model, A, b, WarmLP, its jerk rows) of the last epigraph step
        self.fd_step = settings.fd_step

    def spend(self):
        self.run.check_time()
        used = self.evaluator.evaluations - self.first_evaluation
        if used + 1 > self.settings.max_evaluations:
            raise Stop(StopReason.EVALUATIONS)

    def evaluate(self, u, law, base):
        if law is None:
            return self.evaluator.evaluate(u, base=base)
        self.evaluator.motion_law = law  # restored by run() whatever happens
        return self.evaluator.evaluate(u, base=base)

    def jacobian(self, base):
        """Values at ``base`` and their forward differences, one column per variable.

        The path columns are evaluated together (``Evaluator.evaluate_many``, a chunk at
        a time, each trial reduced to its values at once: keeping 63 whole evaluations,
        ≈ 1 MB each, cost 10,000 page faults and 40 % of a case-A Jacobian): first every
        column's first FD sign, then, in a second pass, the other sign of the columns
        whose first one failed. The evaluation budget is spent as if one by one."""
        space, settings = self.space, self.settings
        limits = _limit_rows(base, self.evaluator.robot, settings.limit_fraction)
        j0, l0 = _values(base, limits)
        # Built by rows (one contiguous row per variable), used as its transpose J.
        JT = np.zeros((space.n, j0.size))
        L = [np.zeros((v.size, space.n)) for v in l0]
        g = np.zeros(space.n)
        frozen = np.zeros(space.n, bool)
        signs = {k: list(space.fd_signs(base.u, k, self.fd_step)) for k in range(space.n)}
        columns, pending = {}, [k for k in range(space.n) if signs[k]]
        while pending:
            self.run.check_time()
            used = self.evaluator.evaluations - self.first_evaluation
            room = settings.max_evaluations - used
            batch, rest = pending[:room], pending[room:]
            trials = {}
            path = []
            for k in batch:
                h = signs[k].pop(0)
                d = np.zeros(space.n)
                d[k] = h
                try:
                    u, law_k = space.apply(base.u, self.law, d)
                except DrakeRelaxError:
                    continue
                if k < space.n_path:
                    path.append((k, u))
                else:
                    try:
                        trial = self.evaluator.evaluate_motion_law(law_k, base)
                    except DrakeRelaxError:
                        continue
                    trials[k] = (_values(trial, limits), trial.cost, h)
            chunk = self.evaluator.chunk
            for first in range(0, len(path), chunk):
                part = path[first : first + chunk]
                evaluated = self.evaluator.evaluate_many(
                    [u for _, u in part], base=base, return_exceptions=True
                )
                for (k, u), trial in zip(part, evaluated):
                    if isinstance(trial, DrakeRelaxError):
                        continue  # unreachable, or a degenerate path
                    i = space.coords[k][0]
                    if np.max(np.abs(trial.q[i] - base.q[i])) > settings.branch_tol:
                        continue  # the IK jumped branch: not a derivative
                    step = space.step_of(k, base.u, u)
                    trials[k] = (_values(trial, limits), trial.cost, step)
            for k in batch:
                if k in trials and abs(trials[k][2]) > 1e-3 * self.fd_step:
                    columns[k] = trials[k]
            if rest:
                raise Stop(StopReason.EVALUATIONS)
            pending = [k for k in batch if k not in columns and signs[k]]
        for k in range(space.n):
            if k not in columns:
                frozen[k] = True  # a zero column: keep the coordinate still this step
                continue
            (jt, lt), cost, step = columns[k]
            JT[k] = (jt - j0) / step
            for m in range(len(L)):
                L[m][:, k] = (lt[m] - l0[m]) / step
            g[k] = (cost - base.cost) / step
        return _Model(limits, j0, l0, JT.T, L, g, frozen)

    def constraints(self, model, current, delta):
        """Bounds and all inequality rows (parameter sets and linearised limits)."""
        lo, hi, A, b = self.space.constraints(current.u, self.law, delta)
        lo[model.frozen], hi[model.frozen] = 0.0, 0.0
        for Lm, v, (_, _, low, high) in zip(model.L, model.l0, model.limits):
            if v.size:
                upper, lower = np.isfinite(high), np.isfinite(low)
                A = np.vstack([A, Lm[upper], -Lm[lower]])
                # A row already broken (an infeasible start) asks only not to get worse.
                b = np.concatenate(
                    [b, np.maximum(high - v, 0)[upper], np.maximum(v - low, 0)[lower]]
                )
        return lo, hi, A, b

    def epigraph_step(self, model, lo, hi, A, b):
        """min t s.t. ±(j0 + J d) ≤ t, by constraint generation; (d, predicted cost).

        The LP is kept (:class:`WarmLP`) while the linearisation and the fixed rows stay
        the same: the generation rounds add rows to it, and a rejected step's smaller
        trust region only changes its bounds, so HiGHS goes on from its last basis."""
        settings, j0, J = self.settings, model.j0, model.J
        nq = self.run.best.samples.qddd.shape[1]
        signed = np.concatenate([j0, -j0])

        def peaks(values, level):
            grid = values.reshape(2, -1, nq)
            return np.concatenate(
                [_peaks(grid[0], grid[0] > level), j0.size + _peaks(grid[1], grid[1] > level)]
            )

        rows = peaks(signed, (1 - settings.active_fraction) * np.max(signed))
        if self.rows is not None:
            rows = np.union1d(rows, self.rows).astype(int)
        lp, in_lp = self._lp_for(model, lo, hi, A, b)

        def add(new):
            new = np.setdiff1d(new, in_lp).astype(int)
            sign = np.where(new < j0.size, 1.0, -1.0)[:, None]
            lp.add_rows(np.hstack([sign * J[new % j0.size], -np.ones((new.size, 1))]), -signed[new])
            return np.union1d(in_lp, new).astype(int)

        in_lp = add(rows)
        for _ in range(settings.max_rounds):
            x = lp.solve()
            if x is None:
                self._lp = None
                return None
            d, t = x[:-1], x[-1]
            linear = j0 + J @ d
            model_signed = np.concatenate([linear, -linear])
            missing = peaks(model_signed, t * (1 + 1e-9) + 1e-12)
            if missing.size == 0:
                break
            # The worst missing peaks first, so the rounds stay few and small.
            order = np.argsort(-model_signed[missing])[: settings.rows_per_round]
            in_lp = add(missing[order])
        self._lp = (model, A, b, lp, in_lp)
        # Only the rows near binding seed the next linearisation's LP, so it stays small.
        self.rows = in_lp[model_signed[in_lp] >= (1 - settings.active_fraction) * t]
        return d, float(np.max(np.abs(linear)))

    def _lp_for(self, model, lo, hi, A, b):
        """The kept LP and its jerk rows when ``model`` and the fixed rows are the last
        step's (with the new bounds), else a new LP holding the fixed rows."""
        bounds_lo, bounds_hi = np.append(lo, 0.0), np.append(hi, np.inf)
        if self._lp is not None:
            kept_model, kept_A, kept_b, lp, in_lp = self._lp
            if kept_model is model and np.array_equal(kept_A, A) and np.array_equal(kept_b, b):
                lp.set_bounds(bounds_lo, bounds_hi)
                return lp, in_lp
        n = model.J.shape[1]
        cost = np.zeros(n + 1)
        cost[-1] = 1.0
        lp = WarmLP(cost, bounds_lo, bounds_hi)
        lp.add_rows(np.hstack([A, np.zeros((len(b), 1))]), b)
        return lp, np.zeros(0, int)

    def smooth_step(self, model, lo, hi, A, b, current):
        """A trust-region step of a smooth model: Gauss–Newton on the jerk samples for
        ``rms_joint_jerk``, the linear model of the cost otherwise."""
        j0, J = model.j0, model.J
        if self.evaluator.cost is rms_joint_jerk:

            def mean_square(d):
                r = j0 + J @ d
                return r @ r / r.size, 2 * J.T @ r / r.size

            constraints = (
                [{"type": "ineq", "fun": lambda d: b - A @ d, "jac": lambda d: -A}]
                if len(b)
                else []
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

    def restoration_step(self, model, lo, hi, A, b, current):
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

    def iterate(self, current):
        """The SLP loop from ``current``; returns when a stop is raised."""
        settings, run = self.settings, self.run
        epigraph = self.evaluator.cost is max_joint_jerk
        delta, model = settings.trust_region, None
        recoveries = settings.recoveries
        window_start = 0  # the gain test looks at the iterations since the last recovery
        for _ in range(settings.iterations):
            if model is None:
                model = self.jacobian(current)
            self.spend()
            lo, hi, A, b = self.constraints(model, current, delta)
            if current.clearance is not None and current.clearance.min() < 0:
                outcome = self.restoration_step(model, lo, hi, A, b, current)
            else:
                outcome = (
                    self.epigraph_step(model, lo, hi, A, b)
                    if epigraph
                    else self.smooth_step(model, lo, hi, A, b, current)
                )
            candidate, predicted = None, None
            if outcome is not None:
                d, predicted = outcome
                try:
                    u, law = self.space.apply(current.u, self.law, d)
                    candidate = self.evaluate(u, law if self.law is not None else None, current)
                except DrakeRelaxError:
                    candidate = None
                finally:
                    if self.law is not None:
                        self.evaluator.motion_law = self.law
            if (
                candidate is not None
                and run.admissible(candidate, than=current)
                and (candidate.cost < current.cost or frees_clearance(candidate, current))
            ):
                ratio = (
                    1.0
                    if predicted is None
                    else (current.cost - candidate.cost) / max(current.cost - predicted, 1e-300)
                )
                at_edge = np.max(np.abs(d)) > 0.9 * delta
                current, model = candidate, None
                run.offer(candidate)
                if self.law is not None:
                    self.law = current.trajectory.motion_law
                    self.evaluator.motion_law = self.law
                if ratio >= 0.75 and at_edge:
                    delta = min(delta * settings.grow, settings.trust_region_max)
                elif ratio < 0.25:
                    delta *= settings.shrink
            else:
                delta *= settings.shrink  # the same Jacobian, a smaller box
            run.end_iteration()
            if delta < settings.trust_region_min:
                if recoveries == 0:
                    raise Stop(StopReason.TRUST_REGION)
                # Collapsed on one linearisation: try another (a larger FD step sees past
                # sample noise and small kinks), from the initial trust region.
                recoveries -= 1
                self.fd_step *= settings.recovery_fd_factor
                delta, model, self.rows = settings.trust_region, None, None
                window_start = len(run.history)
            w, history = settings.gain_window, run.history
            colliding = current.clearance is not None and current.clearance.min() < 0
            if colliding:
                window_start = len(history)  # restoring clearance: the cost may rise
            elif len(history) - window_start > w and history[-1 - w] - history[-1] < (
                settings.gain_floor * history[-1 - w]
            ):
                raise Stop(StopReason.CONVERGED)
        raise Stop(StopReason.ITERATIONS)


def minimax(evaluator, start, settings=None, run=None, law_nodes=0):
    """Minimise the max joint jerk over all via-volume coordinates (and the law) by SLP.

    Parameters
    ----------
    evaluator : Evaluator
        Its ``motion_law`` is the best path's law on return.
    start : Evaluation
        The starting path (normally feasible: a feasible start keeps every step so).
    settings : MinimaxSettings, optional
    run : Run, optional
        Shared bookkeeping (best so far, stops, callback); a new one by default.
    law_nodes : int
        Optimise the interior values of a ``nodes`` law of this many nodes jointly with
        the path (0: the law stays fixed). Another law is first sampled into one.

    Returns
    -------
    best : Evaluation
        Never worse than ``start``.
    history : list of float
        Best cost after each iteration, the start's first.
    """
    settings = settings or MinimaxSettings()
    if run is None:  # called on its own: the stops end here
        run = Run(start, require_feasible=start.feasibility.ok)
        method = functools.partial(minimax, law_nodes=law_nodes)
        return run.execute(method, evaluator, settings)
    if evaluator.cost is not max_joint_jerk:
        run.notes.append(
            "the cost is not a maximum: minimax took smooth trust-region steps "
            + (
                "(Gauss-Newton, SLSQP)"
                if evaluator.cost is rms_joint_jerk
                else "(linear model of the cost, LP)"
            )
        )
    law = None
    if law_nodes:
        law = evaluator.motion_law
        if not (isinstance(law, Nodes) and law.values.size == law_nodes):
            law = nodes_from(law, law_nodes)
        evaluator.motion_law = law
        start = evaluator.evaluate_motion_law(law, start)
        run.offer(start)
    search = _Minimax(evaluator, run, settings, StepSpace(evaluator.volumes, law_nodes), law)
    try:
        search.iterate(start)
    finally:
        evaluator.motion_law = run.best.trajectory.motion_law
    return run.best, run.history
