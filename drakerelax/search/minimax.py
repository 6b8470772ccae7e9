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

with the exact (forward-mode) Jacobian of :mod:`drakerelax.search.linear_model` by
default (``jacobian: analytic``), or forward differences (``finite_difference``, the
reference: one column per free coordinate, each changing one via-point (one IK) or one
law node (no IK)). The LPs are in :mod:`drakerelax.search.minimax_lp` (HiGHS). Constraint
generation keeps them small: the LP starts from the time-local peaks of the signed
jerk within ``active_fraction`` of the maximum (and the rows that bound the previous
LP), then adds every peak the step would push above t and solves again, so the result
is the LP over all samples. A step is kept only when the *true* re-evaluated cost drops
and the candidate keeps the limits (when the start did); Δ grows after a good step at
the box's edge and shrinks after a bad one (a rejected step re-uses the Jacobian, so it
costs one evaluation).

Stopping. The max-jerk cost is not smooth: its arg-max jumps between samples and
joints, and the jerk itself jumps where a sample crosses a re-spline knot. The
acceptance test always uses the true cost, so a model that misleads costs rejected
steps, never a wrong answer. The trust-region floor (1e-4) and the gain floor (0.1 %
over 6 iterations) stop the search. Before it stops on a collapsed trust region, it
re-linearises (``recoveries``, default 2) from the initial trust region and a fresh
set of LP rows, by forward differences with the FD step divided by 4 each time. With
exact derivatives too: they cannot see what stalls the search there -- the jerk of a
sample jumps where a re-spline knot at a via-point passes it, and the exact derivative
is that of one side -- while a difference over a larger step sees past such jumps and
small kinks. Each recovery's differenced linearisation is used until a step is kept;
the next one is exact again.

Forward differences were inaccurate (median relative error 3e-3 on the LP's rows at
the start, up to 121 next to a knot) and made the result depend on round-off: a change
of one input by 1e-9 moved case A's optimum by 25 %. The exact Jacobian costs a few
evaluations' time instead of one evaluation per column (benchmarks/bench_jacobian.py).

Costs other than ``max_joint_jerk`` get a smooth model on the same Jacobian, and the
run says so in its notes: Gauss–Newton steps (SLSQP) for ``rms_joint_jerk``, linear
trust-region steps (LP) on the cost gradient for any other callable.
"""

import functools

import numpy as np

from drakerelax.errors import DrakeRelaxError, StopReason
from drakerelax.evaluation.costs import max_joint_jerk, rms_joint_jerk
from drakerelax.motion import Nodes, nodes_from
from drakerelax.scenario.schema import MinimaxSettings
from drakerelax.search.core import (
    JACOBIAN_EVALUATIONS,
    Run,
    Stop,
    budget_spent,
    frees_clearance,
)
from drakerelax.search.linear_model import analytic_model, finite_difference_model
from drakerelax.search.minimax_lp import (
    EpigraphLP,
    restoration_step,
    smooth_step,
    step_constraints,
)
from drakerelax.search.parameter_sets import StepSpace
from drakerelax.trajectory.knot_ends import max_jerk_off_grid


class _Minimax:
    """One SLP run; see the module docstring."""

    def __init__(self, evaluator, run, settings, space, law):
        self.evaluator, self.run, self.settings = evaluator, run, settings
        self.space, self.law = space, law
        self.first_budget = budget_spent(evaluator)
        nq = run.best.samples.qddd.shape[1]
        self.lp = EpigraphLP(settings, nq)
        self.fd_step = settings.fd_step
        self.analytic = settings.jacobian == "analytic" and self._analytic_applies(run)
        self.differenced = False  # a recovery's finite-difference linearisation is due

    def _analytic_applies(self, run):
        """Whether the exact Jacobian covers this problem; a note says why not."""
        why = ""
        if self.evaluator.cost not in (max_joint_jerk, rms_joint_jerk):
            why = "the cost is no function of the jerk samples alone"
        elif self.evaluator.robot.num_positions - self._held_joint_count() != 6:
            why = "the arm is not six-jointed (its IK is no function of the pose alone)"
            if self._held_joint_count():
                why = "the arm has more than six joints besides its robot.redundancy joint"
        elif getattr(self.evaluator.motion_law, "needs_path_length", False):
            why = "the law depends on the path length"
        if why:
            run.notes.append(f"minimax: finite-difference Jacobians ({why})")
        return not why

    def _held_joint_count(self):
        """1 when every via-point holds a redundant joint (``robot.redundancy``), else 0."""
        volumes = self.evaluator.volumes
        held = [getattr(v, "joint_index", None) is not None for v in volumes]
        return int(bool(held) and all(held))

    def used(self):
        """Evaluations spent, an analytic Jacobian counted as JACOBIAN_EVALUATIONS."""
        return budget_spent(self.evaluator) - self.first_budget

    def spend(self, count=1):
        self.run.check_time()
        if self.used() + count > self.settings.max_evaluations:
            raise Stop(StopReason.EVALUATIONS)

    def peak(self, evaluation):
        """What the step minimises: the cost, and for the max jerk the max with the jerk
        at the re-spline's knots and the law's breaks, which the grid does not see
        (trajectory/knot_ends.py: with exact derivatives the SLP otherwise learns to hide
        a peak between samples)."""
        if self.evaluator.cost is not max_joint_jerk:
            return evaluation.cost
        peak = evaluation.__dict__.get("_peak")
        if peak is None:
            peak = evaluation._peak = max(evaluation.cost, max_jerk_off_grid(evaluation.trajectory))
        return peak

    def better(self, candidate, current):
        """A lower cost (the reported one: the history stays monotone) and a lower peak."""
        return candidate.cost < current.cost and self.peak(candidate) < self.peak(current)

    def evaluate(self, u, law, base):
        if law is None:
            return self.evaluator.evaluate(u, base=base)
        self.evaluator.motion_law = law  # restored by run() whatever happens
        return self.evaluator.evaluate(u, base=base)

    def jacobian(self, base):
        """The linearisation at ``base`` (:mod:`drakerelax.search.linear_model`)."""
        if self.differenced:
            self.differenced = False
            model = finite_difference_model(self, base)
            self.fd_step *= self.settings.recovery_fd_factor
            return model
        if self.analytic:
            self.spend(JACOBIAN_EVALUATIONS)
            try:
                return analytic_model(
                    self.evaluator,
                    self.space,
                    self.law,
                    base,
                    self.settings.limit_fraction,
                    keep_across=self.lp.bound_across(),
                )
            except DrakeRelaxError as error:
                self.run.notes.append(f"minimax: a finite-difference Jacobian ({error})")
        return finite_difference_model(self, base)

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
            lo, hi, A, b = step_constraints(self.space, self.law, model, current, delta)
            if current.clearance is not None and current.clearance.min() < 0:
                outcome = restoration_step(model, lo, hi, A, b)
            elif epigraph:
                outcome = self.lp.step(model, lo, hi, A, b)
            else:
                outcome = smooth_step(self.evaluator.cost, model, lo, hi, A, b, current)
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
                and (self.better(candidate, current) or frees_clearance(candidate, current))
            ):
                now = self.peak(current)
                ratio = (
                    1.0
                    if predicted is None
                    else (now - self.peak(candidate)) / max(now - predicted, 1e-300)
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
            w, history = settings.gain_window, run.costs
            colliding = current.clearance is not None and current.clearance.min() < 0
            if colliding:
                window_start = len(history)  # restoring clearance: the cost may rise
            stalled = (
                not colliding
                and len(history) - window_start > w
                and history[-1 - w] - history[-1] < settings.gain_floor * history[-1 - w]
            )
            if stalled and not (self.analytic and recoveries):
                raise Stop(StopReason.CONVERGED)
            if delta < settings.trust_region_min or stalled:
                # (exact derivatives stall on the jumps a difference sees past: a stall
                # is a collapse then)
                if recoveries == 0:
                    raise Stop(StopReason.TRUST_REGION)
                # Collapsed on one linearisation: from the initial trust region again,
                # with another linearisation when differenced (a larger FD step sees
                # past sample noise and small kinks); an exact one is the same.
                recoveries -= 1
                if self.analytic:
                    self.differenced = True  # the next linearisation only
                else:
                    self.fd_step *= settings.recovery_fd_factor
                model, delta = None, settings.trust_region
                self.lp.reset()
                window_start = len(run.costs)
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
