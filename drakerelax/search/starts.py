"""Local runs of ``minimax`` from several starts, in this process or on an executor: what
every strategy of the ``global`` method shares.

A start is a :class:`~drakerelax.search.warm_start.StartPoint` (parameters, the IK
solutions to warm-start from, law values) and optionally another IK seed for the first
via-point (an IK branch). Before its local run a start is *admitted*: its IK must reach
every via-point and, when the whole run keeps the limits, it must keep them too. A start
that is not admitted is never skipped silently: the strategy redraws it
(:func:`admit_or_redraw`) and the notes count what happened.

On an executor (a ``concurrent.futures`` executor or a Dask ``Client``), each task
rebuilds the scenario from its YAML in the worker (Drake objects do not pickle), runs the
local search and returns parameters, IK solutions and law values, which are evaluated
again here (warm-started from those IK solutions, so on the worker's branch): the result
is verified in this process, never trusted from the worker.
"""

import functools
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from drakerelax.errors import DrakeRelaxError, StopReason
from drakerelax.motion import Nodes
from drakerelax.scenario.schema import MinimaxSettings
from drakerelax.search.core import Run, Stop, budget_spent, one_blas_thread
from drakerelax.search.minimax import minimax
from drakerelax.search.warm_start import StartPoint, evaluate_start


@dataclass
class LocalStart:
    """A start of a local run."""

    point: StartPoint
    q_seed: Optional[np.ndarray] = None  #: the first via-point's IK seed (another branch)


def evaluate(evaluator, start, law=None):
    """The evaluation of ``start`` (IK warm-started from its saved configurations, or
    chained from its ``q_seed``) under ``law``, else the start's own law values, else the
    evaluator's law; raises IKError when it is unreachable."""
    if law is None and start.point.law_values is not None:
        law = Nodes(evaluator.motion_law.duration, start.point.law_values)
    seed = evaluator.q_seed
    if start.q_seed is not None:
        evaluator.q_seed = np.asarray(start.q_seed, float)
    try:
        return evaluate_start(evaluator, start.point, law)
    finally:
        evaluator.q_seed = seed


def admitted(evaluator, start, require_feasible, law=None):
    """The evaluation of ``start`` when it may start a local run, else None."""
    try:
        origin = evaluate(evaluator, start, law)
    except DrakeRelaxError:
        return None
    if require_feasible and not origin.feasibility.ok:
        return None
    return origin


def admit_or_redraw(evaluator, draw, redraws, require_feasible, law=None):
    """``draw(k)`` for k = 0, 1, ... until a start is admitted (at most ``redraws``
    redraws): ``(start, evaluation, redraws used)``, the evaluation None when none was."""
    for k in range(redraws + 1):
        start = draw(k)
        origin = admitted(evaluator, start, require_feasible, law)
        if origin is not None:
            return start, origin, k
    return start, None, redraws


def local_run(evaluator, origin, local, law_nodes, run):
    """One ``minimax`` run from ``origin`` under the whole run's deadline; its best. A
    time-budget stop or Ctrl-C ends the whole run (after offering the best)."""
    sub = Run(origin, run.deadline, run.require_feasible)
    sub.execute(functools.partial(minimax, law_nodes=law_nodes), evaluator, local)
    if sub.stopped_by in (StopReason.TIME_BUDGET, StopReason.INTERRUPTED):
        run.offer(sub.best)
        raise Stop(sub.stopped_by)
    return sub.best


def budgeted(local, total, evaluator, first_spent, share):
    """``local`` with at most ``share`` evaluations and no more than what is left of
    ``total`` since ``first_spent`` (both as :func:`budget_spent` counts); Stop when
    nothing is left."""
    left = total - (budget_spent(evaluator) - first_spent)
    if left <= 0:
        raise Stop(StopReason.EVALUATIONS)
    return replace(local, max_evaluations=int(min(local.max_evaluations, share, left)))


def point_of(evaluation):
    """The :class:`StartPoint` of an evaluation (its parameters, IK solutions, law)."""
    law = evaluation.trajectory.motion_law
    return StartPoint(
        u=[np.array(u, float) for u in evaluation.u],
        q=np.array(evaluation.q, float),
        law_values=np.array(law.values) if isinstance(law, Nodes) else None,
        source="a global start",
    )


def run_starts(evaluator, run, starts, local, law_nodes, executor, scenario):
    """A local run from each of ``starts`` (``(LocalStart, evaluation)`` pairs, admitted),
    in this process or on ``executor``, each under the law its evaluation has; each best
    is offered to ``run`` and counts as one iteration. Returns the bests (verified here),
    in the order of ``starts``; the evaluator's law is left as it was."""
    law = evaluator.motion_law
    try:
        if executor is not None and scenario is not None and scenario.spec is not None:
            return _on_executor(evaluator, run, starts, local, law_nodes, executor, scenario)
        if executor is not None and starts:
            run.notes.append(
                "global: the starts ran in this process: a scenario built in Python "
                "cannot be rebuilt in a worker"
            )
        bests = []
        for _, origin in starts:
            evaluator.motion_law = origin.trajectory.motion_law
            best = local_run(evaluator, origin, local, law_nodes, run)
            run.offer(best)
            run.end_iteration()
            bests.append(best)
        return bests
    finally:
        evaluator.motion_law = law


def _law_values(evaluation):
    law = evaluation.trajectory.motion_law
    return np.array(law.values) if isinstance(law, Nodes) else None


def _on_executor(evaluator, run, starts, local, law_nodes, executor, scenario):
    from drakerelax.scenario import dump_spec

    text = dump_spec(scenario.spec)
    futures = [
        executor.submit(
            start_task,
            text,
            str(scenario.base_dir),
            start,
            _law_values(origin),
            local,
            law_nodes,
            run.require_feasible,
        )
        for start, origin in starts
    ]
    bests = []
    for (_, origin), future in zip(starts, futures):
        outcome = future.result()
        run.check_time()
        best = origin
        if outcome is not None:
            outcome, (spent, jacobians) = outcome
            values = outcome.law_values if outcome.law_values is not None else _law_values(origin)
            law = None if values is None else Nodes(origin.trajectory.duration, values)
            try:  # verified here: warm-started from the worker's IK solutions
                best = evaluate(evaluator, LocalStart(outcome), law)
            except DrakeRelaxError:
                best = origin
            # The worker's local run counts, as in this process (its result's re-evaluation
            # here once, not twice): the budgets of both ways agree.
            evaluator.evaluations += spent - 1
            evaluator.jacobians += jacobians
        run.offer(best)
        run.end_iteration()
        bests.append(best)
    return bests


@one_blas_thread
def start_task(scenario_yaml, base_dir, start, law_values, local, law_nodes, require_feasible):
    """Worker side of one start: rebuild the problem, run ``minimax`` from ``start``;
    returns the best's :class:`StartPoint` and the evaluations and Jacobians of the local
    run, or None when the start is not admitted."""
    from drakerelax.evaluation.evaluator import Evaluator
    from drakerelax.scenario import scenario_from_yaml

    scenario = scenario_from_yaml(scenario_yaml, base_dir)
    evaluator = Evaluator.of(scenario)
    law = Nodes(scenario.motion_law.duration, law_values) if law_values is not None else None
    origin = admitted(evaluator, start, require_feasible, law)
    if origin is None:
        return None
    local = local if isinstance(local, MinimaxSettings) else MinimaxSettings(**vars(local))
    admitted_at, jacobians_at = evaluator.evaluations, evaluator.jacobians
    sub = Run(origin, None, require_feasible)
    best, _ = sub.execute(functools.partial(minimax, law_nodes=law_nodes), evaluator, local)
    return point_of(best), (evaluator.evaluations - admitted_at, evaluator.jacobians - jacobians_at)
