"""``optimize``: one entry point for every search method.

It builds the evaluator of a scenario, evaluates the nominal path, runs the motion-law
search first when the scenario asks for it (case B), runs the chosen method from
:data:`METHODS` with the shared bookkeeping of :class:`~drakerelax.search.core.Run`,
and returns a finished :class:`~drakerelax.search.results.Result` -- speed envelopes included,
computed once on the final and the initial path.
"""

import dataclasses
import functools
import time
from typing import NamedTuple

from drakerelax.check.envelope import trajectory_envelope
from drakerelax.check.limits import Feasibility, unchecked_bounds, unchecked_note
from drakerelax.errors import DrakeRelaxError, StopReason
from drakerelax.evaluation.evaluator import Evaluator
from drakerelax.scenario.schema import GlobalSettings, MinimaxSettings
from drakerelax.search.core import Run, one_blas_thread
from drakerelax.search.global_search import global_search
from drakerelax.search.minimax import minimax
from drakerelax.search.motion_law import law_search
from drakerelax.search.results import Result, via_points_of
from drakerelax.search.rubber_band import RubberBandSettings, rubber_band


class Method(NamedTuple):
    """A search method: its function, the dataclass of its settings, where a scenario
    keeps them (``optimizer.<key>``; None: the top-level ``optimizer`` fields), and
    whether it can optimise the motion law jointly with the path."""

    function: object
    settings: type
    key: object
    joint_law: bool


#: The search methods by name (``optimizer.method``, ``--method``).
METHODS = {
    "rubber_band": Method(rubber_band, RubberBandSettings, None, False),
    "minimax": Method(minimax, MinimaxSettings, "minimax", True),
    "global": Method(global_search, GlobalSettings, "global_search", True),
}
DEFAULT_METHOD = "minimax"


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
    **settings
        Override the method's settings (the fields of its settings dataclass: e.g.
        ``initial_step``, ``repeat_moves`` for ``rubber_band``, ``max_evaluations`` for
        ``minimax``, ``restarts`` for ``global``); None keeps the scenario's.

    Returns
    -------
    Result
        Never worse than the initial path, on any stop: the method's own criterion,
        the time budget, the callback, or Ctrl-C.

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
    initial = evaluator.initial()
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

    def record(run, envelopes=False):
        return _result(
            scenario, method, evaluator, initial, initial_law, run, started, law_history, envelopes
        )

    def on_iteration(run):
        if progress:
            progress(run.iterations, run.best.cost)
        if callback:
            callback(record(run))

    run = Run(initial, deadline, initial.feasibility.ok, on_iteration)
    if law_interrupted:
        run.stopped_by = StopReason.INTERRUPTED
    else:
        run.execute(function, evaluator, config)
    return record(run, envelopes=True)


def _envelope(robot, trajectory):
    """The speed envelope (toppra) of a trajectory; None when it cannot be computed."""
    try:
        return trajectory_envelope(trajectory, robot.velocity_limits, robot.acceleration_limits)
    except DrakeRelaxError:
        return None


def _result(
    scenario, method, evaluator, initial, initial_law, run, started, law_history, envelopes
):
    """The :class:`Result` of a run; with ``envelopes``, the speed envelopes of the final
    and the initial path too (≈ 30 ms each, so only for the final result)."""
    robot, volumes, best = scenario.robot, scenario.volumes, run.best
    wall_time_s = time.perf_counter() - started
    feasibility, initial_feasibility = best.feasibility, initial.feasibility
    clearance = initial_clearance = None
    if envelopes and evaluator.clearance is not None:
        # The proof on every sample and at the via-points, by Drake's scene graph; it
        # replaces the search's subsampled check among the violations.
        rate = scenario.sample_rate_hz
        clearance, feasibility = _final_clearance(evaluator, best, rate)
        initial_clearance, initial_feasibility = _final_clearance(evaluator, initial, rate)
    return Result(
        scenario=scenario,
        method=method,
        cost_name=scenario.cost_name,
        units=scenario.units,
        initial_cost=run.history[0],
        cost=best.cost,
        history=list(run.history),
        iterations=run.iterations,
        evaluations=evaluator.evaluations,
        wall_time_s=wall_time_s,
        trajectory=best.trajectory,
        via_points=via_points_of(robot, volumes, best),
        feasibility=feasibility,
        duration_s=best.trajectory.duration,
        sample_rate_hz=scenario.sample_rate_hz,
        stopped_by=run.stopped_by,
        notes=list(run.notes) + scenario_notes(scenario, evaluator),
        unchecked=list(_unchecked(scenario)),
        initial_trajectory=initial.trajectory,
        initial_via_points=via_points_of(robot, volumes, initial),
        initial_feasibility=initial_feasibility,
        motion_law=best.trajectory.motion_law,
        initial_motion_law=initial_law,
        motion_law_history=law_history,
        ik_solves=evaluator.ik_solves,
        envelope=_envelope(robot, best.trajectory) if envelopes else None,
        initial_envelope=_envelope(robot, initial.trajectory) if envelopes else None,
        clearance=clearance,
        initial_clearance=initial_clearance,
    )


def _unchecked(scenario):
    unchecked = getattr(scenario, "unchecked", None)
    return unchecked_bounds(scenario.robot) if unchecked is None else unchecked


def scenario_notes(scenario, evaluator):
    """What a result says of the problem itself: the joint bounds it could not be
    checked against, a redundant arm's searched joint, and the collision spheres
    generated for the search."""
    notes = [unchecked_note(kind) for kind in _unchecked(scenario)]
    if getattr(scenario, "redundancy_note", None):
        notes.append(scenario.redundancy_note)
    if evaluator.clearance is not None:
        note = evaluator.clearance.model.geometry.note()
        if note:
            notes.append(note)
    return notes


def _final_clearance(evaluator, evaluation, rate):
    """The final clearance of an evaluation and its feasibility with those collisions."""
    trajectory = evaluation.trajectory
    clearance, collisions = evaluator.clearance.final_check(trajectory, rate, trajectory.via_times)
    limits = [v for v in evaluation.feasibility.violations if v.kind != "collision"]
    violations = sorted(limits + collisions, key=lambda v: (v.time, v.joint, v.kind))
    return clearance, Feasibility(violations)
