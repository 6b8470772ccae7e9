"""``global``: a global layer over ``minimax`` -- multi-start, or CMA-ES -- with a budget.

``minimax`` is local: it follows the linearised jerk downhill from its start. The global
layer gives it other starts and keeps the best verified result:

* ``restarts`` (default): ``minimax`` from the nominal path, then from ``restarts``
  random paths, each volume's parameters drawn uniformly from its parameter set scaled
  by ``shrink`` about u = 0 (kept near the nominal, where IK chains reliably) and
  projected onto it. The draws come from one seeded generator, so a run is
  reproducible. A start whose IK fails, or that breaks a joint limit when the nominal
  path keeps them, is skipped (and counted in the notes).
* ``cma``: CMA-ES (the ``cma`` package) over the same scaled coordinates, started at the
  nominal path with step ``cma_sigma``; an unreachable or limit-breaking candidate
  scores a penalty above any admissible cost. With ``polish`` the best point found is
  finished by one ``minimax`` run.

Every local run shares the time budget and the stops of the whole run; each counts as
one iteration of the history. The restarts are independent: given a
``concurrent.futures``-style ``executor`` (a ``ProcessPoolExecutor``, or a Dask
``Client``), they run there, each task rebuilding the scenario from its YAML in the
worker (Drake objects do not pickle) and returning its parameters, which the caller
re-evaluates once, so the verified result is computed here.
"""

import functools

import numpy as np

from drakerelax.errors import DrakeRelaxError, StopReason
from drakerelax.motion import Nodes
from drakerelax.scenario.schema import GlobalSettings, MinimaxSettings
from drakerelax.search.core import Run, Stop, one_blas_thread
from drakerelax.search.minimax import minimax
from drakerelax.search.parameter_sets import StepSpace


def random_starts(volumes, count, shrink, seed):
    """``count`` parameter sets, one array per volume, drawn uniformly from each volume's
    parameter box scaled by ``shrink`` about u = 0 and projected onto the set."""
    rng = np.random.default_rng(seed)
    starts = []
    for _ in range(count):
        starts.append([v.project(shrink * rng.uniform(v.lower, v.upper)) for v in volumes])
    return starts


def _local(evaluator, start, local, law_nodes, run):
    """One ``minimax`` run from ``start`` under the whole run's deadline; its best."""
    sub = Run(start, run.deadline, run.require_feasible)
    sub.execute(functools.partial(minimax, law_nodes=law_nodes), evaluator, local)
    if sub.stopped_by in (StopReason.TIME_BUDGET, StopReason.INTERRUPTED):
        run.offer(sub.best)
        raise Stop(sub.stopped_by)
    return sub.best


def _budgeted(local, settings, evaluator, first_evaluation, runs):
    """The local settings of one of ``runs`` local runs: an equal share of the global
    evaluation budget (so a run's result does not depend on the runs before it, and
    sequential and parallel restarts agree), and no more than what is left."""
    left = settings.max_evaluations - (evaluator.evaluations - first_evaluation)
    if left <= 0:
        raise Stop(StopReason.EVALUATIONS)
    share = min(local.max_evaluations, settings.max_evaluations // runs, left)
    return MinimaxSettings(**{**vars(local), "max_evaluations": share})


def _restarts(evaluator, start, settings, run, local, law_nodes, executor, scenario):
    first = evaluator.evaluations
    initial_law = evaluator.motion_law
    starts = random_starts(evaluator.volumes, settings.restarts, settings.shrink, settings.seed)
    runs = len(starts) + 1
    if executor is not None and starts:
        if scenario is not None and scenario.spec is not None:
            share = _budgeted(local, settings, evaluator, first, runs)
            return _restarts_on(executor, evaluator, start, run, share, law_nodes, starts, scenario)
        run.notes.append(
            "global: restarts ran in this process: a scenario built in Python "
            "cannot be rebuilt in a worker"
        )
    skipped = 0
    for u in [None] + starts:
        evaluator.motion_law = initial_law
        if u is None:
            origin = start
        else:
            try:
                origin = evaluator.evaluate(u)
            except DrakeRelaxError:
                skipped += 1
                continue
            if run.require_feasible and not origin.feasibility.ok:
                skipped += 1
                continue
        share = _budgeted(local, settings, evaluator, first, runs)
        best = _local(evaluator, origin, share, law_nodes, run)
        run.offer(best)
        run.end_iteration()
    if skipped:
        run.notes.append(
            f"global: {skipped} of {len(starts)} random starts skipped "
            "(unreachable, or breaking a joint limit)"
        )


@one_blas_thread
def _restart_task(scenario_yaml, base_dir, u, law_values, local, law_nodes):
    """Worker side of one restart: rebuild the problem, run minimax from ``u``; returns
    the best parameters and law values (or None when the start is not admissible)."""
    from drakerelax.evaluation.evaluator import Evaluator
    from drakerelax.scenario import scenario_from_yaml

    scenario = scenario_from_yaml(scenario_yaml, base_dir)
    evaluator = Evaluator.of(scenario)
    if law_values is not None:
        evaluator.motion_law = Nodes(scenario.motion_law.duration, law_values)
    nominal = evaluator.initial()
    try:
        origin = evaluator.evaluate(u)
    except DrakeRelaxError:
        return None
    if nominal.feasibility.ok and not origin.feasibility.ok:
        return None
    best, _ = minimax(evaluator, origin, local, law_nodes=law_nodes)
    law = best.trajectory.motion_law
    return [np.array(v) for v in best.u], (law.values if law_nodes else None)


def _restarts_on(executor, evaluator, start, run, local, law_nodes, starts, scenario):
    from drakerelax.scenario import dump_spec

    run.offer(_local(evaluator, start, local, law_nodes, run))
    run.end_iteration()
    initial_law = evaluator.motion_law
    law_values = initial_law.values if isinstance(initial_law, Nodes) else None
    text = dump_spec(scenario.spec)
    futures = [
        executor.submit(
            _restart_task, text, str(scenario.base_dir), u, law_values, local, law_nodes
        )
        for u in starts
    ]
    for future in futures:
        outcome = future.result()
        run.check_time()
        if outcome is None:
            continue
        u, values = outcome
        if values is not None:
            evaluator.motion_law = Nodes(initial_law.duration, values)
        try:
            run.offer(evaluator.evaluate(u))  # verified here, not trusted from the worker
        except DrakeRelaxError:
            pass
        evaluator.motion_law = initial_law
        run.end_iteration()


def _cma(evaluator, start, settings, run, local, law_nodes):
    import cma

    space = StepSpace(evaluator.volumes)
    first = evaluator.evaluations
    penalty = 10.0 * start.cost + 1.0
    lower = np.array([evaluator.volumes[i].lower[j] / span for i, j, span, _ in space.coords])
    upper = np.array([evaluator.volumes[i].upper[j] / span for i, j, span, _ in space.coords])
    options = {
        "seed": settings.seed + 1,
        "bounds": [list(lower), list(upper)],
        "verbose": -9,
        "maxfevals": settings.max_evaluations,
    }
    if settings.cma_population:
        options["popsize"] = settings.cma_population
    es = cma.CMAEvolutionStrategy(np.zeros(space.n), settings.cma_sigma, options)
    zero = [np.zeros(v.num_parameters) for v in evaluator.volumes]
    while not es.stop():
        points, scores = es.ask(), []
        for x in points:
            run.check_time()
            if evaluator.evaluations - first >= settings.max_evaluations:
                raise Stop(StopReason.EVALUATIONS)
            u, _ = space.apply(zero, None, np.asarray(x))
            try:
                candidate = evaluator.evaluate(u, base=run.best)
            except DrakeRelaxError:
                scores.append(penalty)
                continue
            admissible = run.admissible(candidate)
            run.offer(candidate)
            scores.append(candidate.cost if admissible else penalty + candidate.cost)
        es.tell(points, scores)
        run.end_iteration()
    if settings.polish:
        share = _budgeted(local, settings, evaluator, first, 1)
        run.offer(_local(evaluator, run.best, share, law_nodes, run))
        run.end_iteration()


def global_search(
    evaluator, start, settings=None, run=None, law_nodes=0, local=None, executor=None, scenario=None
):
    """The global layer over ``minimax``; see the module docstring.

    Parameters
    ----------
    evaluator : Evaluator
    start : Evaluation
        The nominal path (the first start).
    settings : GlobalSettings, optional
    run : Run, optional
    law_nodes : int
        Optimise a law of this many nodes jointly with the path in every local run.
    local : MinimaxSettings, optional
        Settings of each local ``minimax`` run.
    executor : concurrent.futures.Executor, optional
        Runs the random restarts (``restarts`` strategy); needs ``scenario``.
    scenario : Scenario, optional
        Loaded from YAML (its ``spec``), so that workers can rebuild it.

    Returns
    -------
    best : Evaluation
    history : list of float
        Best cost after each local run (CMA-ES: after each generation).
    """
    settings = settings or GlobalSettings()
    local = local or MinimaxSettings()
    if run is None:
        run = Run(start, require_feasible=start.feasibility.ok)
        method = functools.partial(
            global_search, law_nodes=law_nodes, local=local, executor=executor, scenario=scenario
        )
        return run.execute(method, evaluator, settings)
    if settings.strategy == "cma":
        if law_nodes:
            raise DrakeRelaxError(
                "optimizer.global_search.strategy: cma optimises the path "
                "only; use restarts with a jointly optimised law"
            )
        _cma(evaluator, start, settings, run, local, law_nodes)
    else:
        _restarts(evaluator, start, settings, run, local, law_nodes, executor, scenario)
    evaluator.motion_law = run.best.trajectory.motion_law
    return run.best, run.history
