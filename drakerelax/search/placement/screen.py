"""One pose of the placement search, as a worker task: the screen (reach, position
limits, clearance of the nominal path), then the optimisation under a modest budget
(:func:`evaluate_placement`); and the re-check of a chosen path at another duration."""

import math
import time

import numpy as np

from drakerelax.errors import DrakeRelaxError
from drakerelax.limits import one_line
from drakerelax.search.core import one_blas_thread
from drakerelax.search.placement.poses import HARD_KINDS, set_duration


@one_blas_thread
def evaluate_placement(scenario_yaml, base_dir, max_evaluations, warm_u=None):
    """Worker side of one pose: rebuild the placed scenario from its YAML, screen its
    nominal path, run ``minimax`` on it (from ``warm_u`` when that is admissible and
    cheaper), and return plain numbers (a dict of :class:`Placement` fields)."""
    from drakerelax.check.envelope import trajectory_envelope
    from drakerelax.evaluation.evaluator import Evaluator
    from drakerelax.scenario import scenario_from_yaml
    from drakerelax.search.core import Run
    from drakerelax.search.driver import method_settings
    from drakerelax.search.minimax import minimax

    started = time.perf_counter()

    def done(**values):
        return dict(values, wall_time_s=time.perf_counter() - started)

    try:
        scenario = scenario_from_yaml(scenario_yaml, base_dir)
        evaluator = Evaluator.of(scenario)
        nominal = evaluator.initial()
    except DrakeRelaxError as error:
        return done(screen=f"unreachable: {one_line(error, 150)}")
    hard = [v for v in nominal.feasibility.violations if v.kind in HARD_KINDS]
    if hard:
        return done(screen=f"nominal path: {one_line(hard[0], 150)}", initial_cost=nominal.cost)
    start, warm = nominal, False
    if warm_u is not None:
        try:
            candidate = evaluator.evaluate([np.asarray(v, float) for v in warm_u])
        except DrakeRelaxError:
            candidate = None
        if (
            candidate is not None
            and candidate.cost < nominal.cost
            and (candidate.feasibility.ok or not nominal.feasibility.ok)
            and not any(v.kind in HARD_KINDS for v in candidate.feasibility.violations)
        ):
            start, warm = candidate, True
    settings = method_settings("minimax", scenario.optimizer, {"max_evaluations": max_evaluations})
    run = Run(start, None, start.feasibility.ok)
    try:
        run.execute(minimax, evaluator, settings)
    except DrakeRelaxError:  # an IK failure inside the search: keep the best so far
        pass
    best = run.best
    robot = scenario.robot
    try:
        envelope = trajectory_envelope(
            best.trajectory, robot.velocity_limits, robot.acceleration_limits
        )
    except DrakeRelaxError:
        envelope = None
    margin = envelope.margin if envelope is not None else math.nan
    clearance = best.clearance
    return done(
        screen="ok",
        initial_cost=float(nominal.cost),
        cost=float(best.cost),
        feasible=bool(best.feasibility.ok),
        hard_ok=not any(v.kind in HARD_KINDS for v in best.feasibility.violations),
        margin=float(margin),
        shortest_duration_s=float(best.trajectory.duration * margin),
        min_duration_s=float(envelope.min_duration_s) if envelope is not None else math.nan,
        clearance_m=float(np.min(clearance))
        if clearance is not None and clearance.size
        else math.nan,
        evaluations=int(evaluator.evaluations),
        warm_started=warm,
        u=[np.asarray(v, float).tolist() for v in best.u],
    )


def check_path_at(scenario_yaml, base_dir, u, duration_s):
    """Whether the path with parameters ``u`` keeps every limit under the scenario's law
    played at ``duration_s`` (worker-free; the chosen path's re-check)."""
    from drakerelax.evaluation.evaluator import Evaluator
    from drakerelax.scenario import parse_spec, scenario_from_yaml
    from drakerelax.scenario.yaml_checks import dump_spec

    spec = parse_spec(scenario_yaml)
    set_duration(spec, duration_s)
    scenario = scenario_from_yaml(dump_spec(spec), base_dir)
    evaluator = Evaluator.of(scenario)
    try:
        nominal = evaluator.initial()  # the IK of u warm-started from the nominal chain
        return evaluator.evaluate([np.asarray(v, float) for v in u], base=nominal).feasibility
    except DrakeRelaxError:
        return None
