"""Bookkeeping every search method shares: the best evaluation so far, the stops, the
acceptance rule, progress and the callback.

A method is a function ``method(evaluator, start, settings, run) -> (best, history)``.
It offers candidates to ``run`` (which keeps the best admissible one), calls
``run.check_time()`` before each costly step and ``run.end_iteration()`` after each
iteration (a sweep, an SLP step ...), and raises :class:`Stop` to end early. Whatever
ends the run -- its own criterion, a :class:`Stop`, ``StopIteration`` from the
callback, or Ctrl-C -- ``run.best`` and ``run.history`` hold the best path found.

``run.history`` is the best *feasible* cost after each iteration, so it never rises. A
start that breaks a limit or the clearance first goes through a restoration phase: its
iterations are recorded apart, in ``run.restoration_history``, with the violation
measure (:func:`violation_measure`), until a feasible path is found.

The deadline of the run in progress is also kept in a context variable
(:func:`time_left`), so that a solver deep inside a method (an LP) is bounded by the
time left without every call passing it down.
"""

import contextvars
import time

from threadpoolctl import threadpool_limits

from drakerelax.errors import StopReason

#: What one analytic Jacobian counts against ``max_evaluations``: a fixed number, so the
#: budget is predictable; about its cost in evaluations' time on case A
#: (benchmarks/bench_jacobian.py).
JACOBIAN_EVALUATIONS = 8


def budget_spent(evaluator):
    """What an evaluator has spent of a ``max_evaluations`` budget: its evaluations,
    each analytic Jacobian as :data:`JACOBIAN_EVALUATIONS` (minimax's own count, and the
    global layer's over all its local runs)."""
    return evaluator.evaluations + JACOBIAN_EVALUATIONS * evaluator.jacobians


def one_blas_thread(function):
    """``function``, run with OpenBLAS limited to one thread (a decorator).

    For every search's entry point, in this process and in the workers of ``global``,
    ``place`` and ``batch``: the pipeline's matrix products are small (a (2,501 × 21) by
    (21 × 6) per path, a Jacobian by a step), so OpenBLAS's worker threads cost more
    than they share (on 2 cores their spinning between products took 20 % off case A's
    minimax), and a threaded product may sum in another order, which would make a
    worker's result differ from the sequential run's in the last bits."""
    return threadpool_limits.wrap(limits=1, user_api="blas")(function)


#: A move must lower the cost by more than this fraction to count (round-off guard).
RELATIVE_GAIN = 1e-12


#: A colliding path counts as freed by at least this much clearance (m), so that round-off
#: gains never buy cost.
CLEARANCE_GAIN_M = 1e-4


def frees_clearance(candidate, than):
    """Whether ``than`` breaks its clearance margin and ``candidate`` breaks it less (a
    colliding path is freed first, whatever the cost)."""
    c, b = candidate.clearance, than.clearance
    if c is None or b is None or not c.size or not b.size:
        return False
    return float(b.min()) < 0.0 and float(c.min()) > float(b.min()) + CLEARANCE_GAIN_M


def relative_excess(violation):
    """How far a violation is beyond its bound, relative to it (a collision: the
    clearance missing, in fractions of the margin)."""
    if violation.kind == "collision":
        return (violation.limit - violation.value) / max(abs(violation.limit), 1e-3)
    return abs(violation.value) / max(abs(violation.limit), 1e-12) - 1.0


def violation_measure(evaluation):
    """How far an evaluation is from feasible: the largest :func:`relative_excess` over
    its violations; 0 when it is feasible."""
    return max([0.0] + [float(relative_excess(v)) for v in evaluation.feasibility.violations])


#: ``time.perf_counter()`` value at which the run in progress stops (None: no budget).
_deadline = contextvars.ContextVar("drakerelax_deadline", default=None)


def time_left():
    """Seconds left before the deadline of the run in progress (None without one)."""
    deadline = _deadline.get()
    return None if deadline is None else deadline - time.perf_counter()


class Stop(Exception):
    """Raised inside a search to end it; carries the :class:`StopReason`."""

    def __init__(self, reason):
        super().__init__(reason.value)
        self.reason = reason


class Run:
    """One search in progress.

    Parameters
    ----------
    start : Evaluation
        The starting path; never worse than what the run returns.
    deadline : float, optional
        ``time.perf_counter()`` value at which to stop.
    require_feasible : bool
        Reject candidates that break a joint limit (set when the start keeps them all:
        the paper checks feasibility during the search, §3.2).
    on_iteration : callable, optional
        ``on_iteration(run)`` after each iteration: progress and the user's callback,
        which may raise ``StopIteration``.
    on_evaluation : callable, optional
        Called for every candidate offered.

    Attributes
    ----------
    best : Evaluation
        The best path so far: feasible as soon as any feasible path was offered.
    history : list of float
        The best feasible cost after each iteration, first the start's (when the start is
        feasible; else from the first iteration that found a feasible path).
    restoration_history : list of dict
        An infeasible start's iterations before a feasible path was found:
        ``{"cost", "violation"}`` of the best path after each (the start's first).
    costs : list of float
        The best cost after each iteration, feasible or not, the start's first (what a
        method's own stopping tests read).
    stopped_by : StopReason
    notes : list of str
    """

    def __init__(
        self, start, deadline=None, require_feasible=True, on_iteration=None, on_evaluation=None
    ):
        self.best = start
        self.history = []
        self.restoration_history = []
        self.costs = []
        self._record(start)
        self.deadline = deadline
        self.require_feasible = require_feasible
        self._limits_kept = all(v.kind == "collision" for v in start.feasibility.violations)
        self.on_iteration = on_iteration
        self.on_evaluation = on_evaluation
        self.stopped_by = StopReason.ITERATIONS
        #: What the user should know of how the search ran (e.g. a fallback model).
        self.notes = []

    def check_time(self):
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            raise Stop(StopReason.TIME_BUDGET)

    def admissible(self, candidate, than=None):
        """Whether ``candidate`` may replace ``than`` (default: the best so far).

        With ``require_feasible`` (the start kept every limit and the clearance) it must
        be feasible. Otherwise it may not break a joint limit the start kept, and a
        clearance shortfall may not grow: a colliding start is freed, never made
        worse, while the cost goes down."""
        if self.require_feasible:
            return candidate.feasibility.ok
        than = self.best if than is None else than
        if self._limits_kept and any(
            v.kind != "collision" for v in candidate.feasibility.violations
        ):
            return False
        c, b = candidate.clearance, than.clearance
        if c is not None and b is not None and c.size and b.size:
            return min(float(c.min()), 0.0) >= min(float(b.min()), 0.0) - 1e-12
        return True

    def offer(self, candidate):
        """Keep ``candidate`` if it is admissible and cheaper; return whether kept."""
        if self.on_evaluation:
            self.on_evaluation()
        if not self.admissible(candidate):
            return False
        if candidate.feasibility.ok != self.best.feasibility.ok:
            # A feasible path beats an infeasible one, whatever the costs.
            if candidate.feasibility.ok:
                self.best = candidate
            return candidate.feasibility.ok
        if frees_clearance(candidate, self.best):
            self.best = candidate  # less collision: better, whatever the cost
            return True
        if candidate.cost < self.best.cost * (1.0 - RELATIVE_GAIN):
            self.best = candidate
            return True
        return False

    def _record(self, best):
        self.costs.append(best.cost)
        if best.feasibility.ok:
            self.history.append(best.cost)
        else:
            self.restoration_history.append(
                {"cost": float(best.cost), "violation": violation_measure(best)}
            )

    def end_iteration(self):
        """Record the best cost of this iteration; progress and callback."""
        self._record(self.best)
        if self.on_iteration:
            try:
                self.on_iteration(self)
            except StopIteration:
                raise Stop(StopReason.CALLBACK) from None

    @property
    def iterations(self):
        return len(self.costs) - 1

    def execute(self, method, evaluator, settings):
        """Run ``method`` and record why it stopped; the best so far on every stop."""
        token = _deadline.set(self.deadline)
        try:
            method(evaluator, self.best, settings, self)
        except Stop as stop:
            self.stopped_by = stop.reason
        except KeyboardInterrupt:
            self.stopped_by = StopReason.INTERRUPTED
        finally:
            _deadline.reset(token)
        return self.best, self.history
