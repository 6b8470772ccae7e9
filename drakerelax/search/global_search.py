"""``global``: a global layer over ``minimax``, with an evaluation and a time budget.

``minimax`` is local: it follows the linearised jerk downhill from its start. The global
layer gives it other starts and keeps the best verified result
(``optimizer.global_search.strategy``):

* ``basin_hopping`` (default): perturb the best path by 5-25 % of each range, ``minimax`` from
  there, polish each new best (:mod:`~drakerelax.search.basin_hopping`).
* ``branches``: every IK branch at via-point 0 whose nominal chain is feasible, each
  optimised (:mod:`~drakerelax.search.branches`).
* ``restarts``: ``minimax`` from the nominal path, then from ``restarts``
  random paths, each volume's parameters drawn uniformly from its parameter set scaled
  by ``shrink`` about u = 0 and projected onto it. A draw whose IK fails, or that breaks
  a limit the nominal path keeps, is redrawn at half the distance from the nominal
  path (up to ``redraws`` times); the notes count the redraws.
* ``cma``: CMA-ES (the ``cma`` package) over the same scaled coordinates, started at the
  nominal path with step ``cma_sigma``; an unreachable or limit-breaking candidate
  scores a penalty above any admissible cost. With ``polish`` the best point found is
  finished by one ``minimax`` run.

Every local run shares the time budget and the stops of the whole run; each counts as
one iteration of the history. The draws come from one seeded generator, so a run is
reproducible. The local runs of a round are independent and run on a
``concurrent.futures``-style ``executor`` (a ``ProcessPoolExecutor``, or a Dask
``Client``) when one is given (:mod:`~drakerelax.search.starts`).
"""

import functools

import numpy as np

from drakerelax.errors import DrakeRelaxError, StopReason
from drakerelax.scenario.schema import GlobalSettings, MinimaxSettings
from drakerelax.search.basin_hopping import basin_hopping
from drakerelax.search.branches import branches
from drakerelax.search.core import Run, Stop, budget_spent
from drakerelax.search.parameter_sets import StepSpace
from drakerelax.search.starts import LocalStart, admit_or_redraw, budgeted, local_run, run_starts
from drakerelax.search.warm_start import StartPoint


def random_starts(volumes, count, shrink, seed):
    """``count`` parameter sets, one array per volume, drawn uniformly from each volume's
    parameter box scaled by ``shrink`` about u = 0 and projected onto the set."""
    rng = np.random.default_rng(seed)
    starts = []
    for _ in range(count):
        starts.append([v.project(shrink * rng.uniform(v.lower, v.upper)) for v in volumes])
    return starts


def _restarts(evaluator, start, settings, run, local, law_nodes, executor, scenario):
    first = budget_spent(evaluator)
    initial_law = evaluator.motion_law
    draws = random_starts(
        evaluator.volumes,
        settings.restarts * (settings.redraws + 1),
        settings.shrink,
        settings.seed,
    )
    runs = settings.restarts + 1
    share = budgeted(
        local, settings.max_evaluations, evaluator, first, settings.max_evaluations // runs
    )
    run.offer(local_run(evaluator, start, share, law_nodes, run))
    run.end_iteration()
    evaluator.motion_law = initial_law  # every restart starts from the initial law
    starts, redrawn, dropped = [], 0, 0
    for r in range(settings.restarts):

        def draw(k, r=r):
            # The k-th redraw of restart r: drawn closer to the nominal path each time.
            u = draws[r * (settings.redraws + 1) + k]
            point = StartPoint(u=[x / 2**k for x in u], q=None, law_values=None, source="")
            return LocalStart(point)

        chosen, origin, used = admit_or_redraw(
            evaluator, draw, settings.redraws, run.require_feasible
        )
        redrawn += used
        if origin is None:
            dropped += 1
        else:
            starts.append((chosen, origin))
    if redrawn or dropped:
        run.notes.append(
            f"global (restarts): {redrawn} random starts redrawn closer to the nominal path "
            f"(unreachable, or breaking a limit); {dropped} of {settings.restarts} dropped "
            "after every redraw"
        )
    share = budgeted(
        local, settings.max_evaluations, evaluator, first, settings.max_evaluations // runs
    )
    run_starts(evaluator, run, starts, share, law_nodes, executor, scenario)


def _cma(evaluator, start, settings, run, local, law_nodes):
    import cma

    space = StepSpace(evaluator.volumes)
    first = budget_spent(evaluator)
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
            if budget_spent(evaluator) - first >= settings.max_evaluations:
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
        share = budgeted(
            local, settings.max_evaluations, evaluator, first, settings.max_evaluations
        )
        run.offer(local_run(evaluator, run.best, share, law_nodes, run))
        run.end_iteration()


#: The strategies with local runs from starts (``cma`` is its own loop).
STRATEGIES = {
    "basin_hopping": basin_hopping,
    "branches": branches,
    "restarts": _restarts,
    "cma": None,
}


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
    if settings.strategy not in STRATEGIES:
        raise DrakeRelaxError(
            f"optimizer.global_search.strategy: unknown strategy '{settings.strategy}' "
            f"(known: {', '.join(STRATEGIES)})"
        )
    if settings.strategy == "cma":
        if law_nodes:
            raise DrakeRelaxError(
                "optimizer.global_search.strategy: cma optimises the path "
                "only; use restarts with a jointly optimised law"
            )
        _cma(evaluator, start, settings, run, local, law_nodes)
    else:
        STRATEGIES[settings.strategy](
            evaluator, start, settings, run, local, law_nodes, executor, scenario
        )
    evaluator.motion_law = run.best.trajectory.motion_law
    return run.best, run.history
