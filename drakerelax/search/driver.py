"""``optimize``: one entry point for every search method.

It builds the evaluator of a scenario, evaluates the nominal path, runs the motion-law
search first when the scenario asks for it (case B), runs the chosen method from
:data:`METHODS` with the shared bookkeeping of :class:`~drakerelax.search.core.Run`,
and returns a finished :class:`~drakerelax.search.results.Result` -- speed envelopes included,
computed once on the final and the initial path.
"""

import dataclasses
import functools
import importlib
import logging
import time
from typing import NamedTuple

from drakerelax.check.envelope import trajectory_envelope
from drakerelax.check.limits import Feasibility
from drakerelax.errors import DrakeRelaxError, IKError, StopReason
from drakerelax.evaluation.evaluator import Evaluator
from drakerelax.scenario.schema import GlobalSettings, MinimaxSettings
from drakerelax.search.core import Run, one_blas_thread
from drakerelax.search.motion_law import law_search
from drakerelax.search.notes import (
    collision_note,
    never_worse,
    scenario_notes,
    start_notes,
    unchecked,
)
from drakerelax.search.results import Result, via_points_of
from drakerelax.search.rubber_band import RubberBandSettings
from drakerelax.search.warm_start import evaluate_start, projected, start_law, start_point


class Method(NamedTuple):
    """A search method: where its function is (``module:name``), the dataclass of its
    settings, where a scenario keeps them (``optimizer.<key>``; None: the top-level
    ``optimizer`` fields), and whether it can optimise the motion law jointly with the
    path."""

    where: str
    settings: type
    key: object
    joint_law: bool

    @property
    def function(self):
        """The method's function, imported on first use: a run imports only its own
        method (minimax's LP solver and the global layer's starts cost ≈ 0.2 s to
        import, which a rubber-band run does not need)."""
        module, name = self.where.split(":")
        return getattr(importlib.import_module(module), name)


#: The search methods by name (``optimizer.method``, ``--method``).
METHODS = {
    "rubber_band": Method(
        "drakerelax.search.rubber_band:rubber_band", RubberBandSettings, None, False
    ),
    "minimax": Method("drakerelax.search.minimax:minimax", MinimaxSettings, "minimax", True),
    "global": Method(
        "drakerelax.search.global_search:global_search", GlobalSettings, "global_search", True
    ),
}
DEFAULT_METHOD = "minimax"
_log = logging.getLogger("drakerelax")


def method_settings(method, optimizer, overrides):
    """The settings of ``method``: the scenario's ``optimizer`` values, then the
    non-None ``overrides``; an unknown method or setting is an error."""
    if method not in METHODS:
        raise DrakeRelaxError(
            f"optimizer.method: unknown method '{method}' (known: {', '.join(METHODS)})"
        )
    entry = METHODS[method]
    names = [f.name for f in dataclasses.fields(entry.settings)]
    given = {k: v for k, v in overrides.items() if v is not None}
    unknown = sorted(set(given) - set(names))
    if unknown:
        raise DrakeRelaxError(
            f"optimize: unknown setting '{unknown[0]}' for method "
            f"'{method}' (known: {', '.join(names)})"
        )
    if entry.key is None:
        values = {name: getattr(optimizer, name) for name in names}
    else:
        stored = getattr(optimizer, entry.key, None)
        values = dataclasses.asdict(stored) if stored is not None else {}
    values.update(given)
    return entry.settings(**values)


@one_blas_thread
def optimize(
    scenario,
    method=None,
    *,
    iterations=None,
    time_budget_s=None,
    callback=None,
    progress=None,
    executor=None,
    start=None,
    speed_envelopes=True,
    reserve_finish=False,
    **settings,
):
    """Relax the path of a scenario.

    Parameters
    ----------
    scenario : Scenario
    method : str, optional
        A name from :data:`METHODS` (default: the scenario's ``optimizer.method``, else
        :data:`DEFAULT_METHOD`).
    iterations : int, optional
        Iterations of the method (sweeps of the rubber band; default: the scenario's).
    time_budget_s : float, optional
        Wall-time budget for the whole run, motion-law search included.
    callback : callable, optional
        ``callback(result)`` after every iteration with the intermediate :class:`Result`;
        it may raise ``StopIteration`` to stop (the best so far is returned).
    progress : callable, optional
        ``progress(iterations_done, cost)``, for progress bars.
    executor : concurrent.futures.Executor, optional
        Where the ``global`` method runs its independent restarts (sequential without).
    start : Result or str or Path, optional
        Continue from this result (or result folder, its ``parameters.json``) instead
        of the nominal path: its parameters projected into the scenario's volumes, its
        IK solutions as warm starts, its law's nodes when the scenario optimises the law
        (:mod:`drakerelax.search.warm_start`). The scenario may differ from the result's
        (moved volumes, other tolerances, another duration) but not in shape.
    speed_envelopes : bool
        Compute the speed envelopes (toppra) of the final and the initial path (tens of
        ms each; a replan in real time goes without).
    reserve_finish : bool
        End the search early enough that the result's own checks (its via-points by FK,
        timed on the start's) fit in the time budget too.
    **settings
        Override the method's settings (the fields of its settings dataclass: e.g.
        ``initial_step``, ``repeat_moves`` for ``rubber_band``, ``max_evaluations`` for
        ``minimax``, ``restarts`` for ``global``); None keeps the scenario's.

    Returns
    -------
    Result
        Never worse than the initial path, on any stop: the method's own criterion,
        the time budget, the callback, or Ctrl-C. A path costlier than the start is
        returned only when it is feasible and the start is not (``notes`` give both
        costs); otherwise the start is, and ``notes`` say why. A start that collides is
        named (pair, distance, margin) before the search, on the ``drakerelax`` logger
        (a warning) and in ``notes``.

    Raises
    ------
    IKError
        When a via-point of the *initial* path is unreachable.
    DrakeRelaxError
        For an unknown method or setting.
    """
    optimizer = scenario.optimizer
    method = method or optimizer.method or DEFAULT_METHOD
    config = method_settings(method, optimizer, dict(settings, iterations=iterations))
    law_spec = optimizer.motion_law
    jointly = law_spec is not None and law_spec.jointly
    if jointly and not METHODS[method].joint_law:
        raise DrakeRelaxError(
            f"optimizer.motion_law.jointly: method '{method}' cannot "
            "optimise the law with the path (use minimax or global)"
        )
    if jointly and method == "global" and config.strategy == "cma":
        raise DrakeRelaxError(
            "optimizer.motion_law.jointly: the global strategy 'cma' "
            "optimises the path only (use strategy: restarts)"
        )
    function = METHODS[method].function
    if METHODS[method].joint_law:
        function = functools.partial(function, law_nodes=law_spec.nodes if jointly else 0)
    if method == "global":
        function = functools.partial(
            function,
            local=method_settings("minimax", optimizer, {}),
            executor=executor,
            scenario=scenario,
        )
    min_step = settings.get("min_step") or optimizer.min_step
    budget = optimizer.time_budget_s if time_budget_s is None else time_budget_s
    started = time.perf_counter()
    deadline = started + budget if budget else None

    evaluator = Evaluator.of(scenario)
    notes = []
    if start is None:
        initial = evaluator.initial()
    else:
        point = start_point(start)
        law_nodes = law_spec.nodes if law_spec is not None else 0
        law = start_law(point, law_nodes, scenario.motion_law.duration)
        try:
            initial, how = evaluate_start(evaluator, point, law, candidates=True, deadline=deadline)
            notes.append(f"warm start from {point.source} ({how}): cost {initial.cost:.6g} here")
        except IKError as error:  # not from its own IK: from the nominal path's, else that
            evaluator.motion_law = law or scenario.motion_law
            nominal = evaluator.initial()
            try:
                initial = evaluator.evaluate(projected(point, evaluator.volumes), base=nominal)
                how = "IK from the nominal path's"
            except IKError:
                evaluator.motion_law = scenario.motion_law
                initial, how = evaluator.initial(), f"unreachable ({error}): the nominal path"
            notes.append(f"warm start from {point.source}: {how}: cost {initial.cost:.6g}")
    initial_law = evaluator.motion_law  # an s_curve law is bound to the nominal path now
    law_history = None
    law_interrupted = False
    if law_spec is not None and not jointly:
        m = law_spec
        law_run = law_search(
            evaluator, initial, m.nodes, m.iterations, m.initial_step, min_step, deadline
        )
        law_history = law_run.history
        law_interrupted = law_run.stopped_by is StopReason.INTERRUPTED
        evaluator.motion_law = law_run.best.trajectory.motion_law
        initial = law_run.best  # case B relaxes the path under the optimised law

    # The final check (Drake's distances on every sample) of each path that may be
    # returned, once: the start's now, to say before the search whether it collides.
    finals = {}

    def final(evaluation):
        if id(evaluation) not in finals:
            finals[id(evaluation)] = (evaluation, _final_check(evaluator, evaluation, scenario))
        return finals[id(evaluation)][1]

    start_note = collision_note(final(initial)[0], "the start")
    if start_note:
        logging.getLogger("drakerelax").warning(start_note)

    def record(run, envelopes=False, speed=False):
        return _result(
            scenario, method, evaluator, initial, initial_law, run, started, law_history,
            final if envelopes else None, speed, initial_points,
        )  # fmt: skip

    def on_iteration(run):
        if progress:
            progress(run.iterations, run.best.cost)
        if callback:
            callback(record(run))

    clock = time.perf_counter()
    initial_points = via_points_of(scenario.robot, scenario.volumes, initial)
    if reserve_finish and deadline is not None:
        # The final via-points cost as much again, and the record about as much.
        deadline -= 2.0 * (time.perf_counter() - clock)
    run = Run(initial, deadline, initial.feasibility.ok, on_iteration)
    run.notes.extend(notes)
    if start_note:
        run.notes.append(start_note + "; the search frees it first")
    for note in start_notes(scenario, evaluator, initial):
        _log.warning("drakerelax: %s", note)  # on stderr before the search, unless handled
        run.notes.append(note)
    if law_interrupted:
        run.stopped_by = StopReason.INTERRUPTED
    else:
        run.execute(function, evaluator, config)
    never_worse(run, initial, final, scenario.units)
    return record(run, envelopes=True, speed=speed_envelopes)


def _envelope(robot, trajectory):
    """The speed envelope (toppra) of a trajectory; None when it cannot be computed."""
    try:
        return trajectory_envelope(trajectory, robot.velocity_limits, robot.acceleration_limits)
    except DrakeRelaxError:
        return None


def _result(
    scenario,
    method,
    evaluator,
    initial,
    initial_law,
    run,
    started,
    law_history,
    final,
    speed=True,
    initial_points=None,
):
    """The :class:`Result` of a run; with ``final`` (the final checks, for the finished
    result), the clearance proof and (with ``speed``) the speed envelopes of the final
    and the initial path too (≈ 30 ms each)."""
    robot, volumes, best = scenario.robot, scenario.volumes, run.best
    wall_time_s = time.perf_counter() - started
    envelopes = final is not None
    feasibility, initial_feasibility = best.feasibility, initial.feasibility
    clearance = initial_clearance = None
    if envelopes and evaluator.clearance is not None:
        # The proof on every sample and at the via-points, by Drake's scene graph; it
        # replaces the search's subsampled check among the violations.
        clearance, feasibility = final(best)
        initial_clearance, initial_feasibility = final(initial)
    return Result(
        scenario=scenario,
        method=method,
        cost_name=scenario.cost_name,
        units=scenario.units,
        initial_cost=initial.cost,
        cost=best.cost,
        history=list(run.history),
        restoration_history=list(run.restoration_history),
        iterations=run.iterations,
        evaluations=evaluator.evaluations,
        jacobians=evaluator.jacobians,
        wall_time_s=wall_time_s,
        trajectory=best.trajectory,
        via_points=via_points_of(robot, volumes, best),
        feasibility=feasibility,
        duration_s=best.trajectory.duration,
        sample_rate_hz=scenario.sample_rate_hz,
        stopped_by=run.stopped_by,
        notes=list(run.notes) + scenario_notes(scenario, evaluator),
        unchecked=list(unchecked(scenario)),
        initial_trajectory=initial.trajectory,
        initial_via_points=initial_points,
        initial_feasibility=initial_feasibility,
        motion_law=best.trajectory.motion_law,
        initial_motion_law=initial_law,
        motion_law_history=law_history,
        ik_solves=evaluator.ik_solves,
        envelope=_envelope(robot, best.trajectory) if envelopes and speed else None,
        initial_envelope=_envelope(robot, initial.trajectory) if envelopes and speed else None,
        clearance=clearance,
        initial_clearance=initial_clearance,
    )


def _final_check(evaluator, evaluation, scenario):
    """``(Clearance or None, Feasibility)``: the evaluation's final clearance (None
    without a clearance check) and its feasibility with those collisions."""
    if evaluator.clearance is None:
        return None, evaluation.feasibility
    return _final_clearance(evaluator, evaluation, scenario.sample_rate_hz)


def _final_clearance(evaluator, evaluation, rate):
    """The final clearance of an evaluation and its feasibility with those collisions."""
    trajectory = evaluation.trajectory
    clearance, collisions = evaluator.clearance.final_check(trajectory, rate, trajectory.via_times)
    limits = [v for v in evaluation.feasibility.violations if v.kind != "collision"]
    violations = sorted(limits + collisions, key=lambda v: (v.time, v.joint, v.kind))
    return clearance, Feasibility(violations)
