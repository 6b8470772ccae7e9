"""The rubber-band pattern search (paper Algorithm 1) and the motion-law search (§4.2 B).

Rubber band: sweep over the via-volumes in path order; on each, a pattern search moves
one coordinate of its parameters at a time by ± its step, keeping a move only when the
cost drops, and repeating a kept move while it keeps paying (Hooke and Jeeves' pattern
move; ``repeat_moves: false`` keeps to one move per coordinate and sweep). Steps start at ``initial_step`` × each coordinate's range and halve after a
sweep that improved nothing. A move that leaves the volume's parameter set is projected
back onto it; a candidate whose IK fails is rejected, and so is one that breaks a joint
limit when the initial path kept them all (the paper checks feasibility during the
search, §3.2). The best path so far is what every stop returns: iterations, minimum step,
wall-time budget, a callback raising ``StopIteration``, or Ctrl-C.
"""

import time

import numpy as np

from drakerelax.envelope import trajectory_envelope
from drakerelax.errors import DrakeRelaxError
from drakerelax.evaluate import Evaluator
from drakerelax.motion_laws import Nodes, nodes_from
from drakerelax.results import Result, via_points_of

#: A move must lower the cost by more than this fraction to count (round-off guard).
_RELATIVE_GAIN = 1e-12


class _Stop(Exception):
    """Raised inside the search to stop it; carries the reason."""

    def __init__(self, reason):
        super().__init__(reason)
        self.reason = reason


class _Search:
    """Shared bookkeeping: best evaluation, stop conditions, acceptance rule."""

    def __init__(self, start, deadline, require_feasible, on_evaluation=None):
        self.best = start
        self.deadline = deadline
        self.require_feasible = require_feasible
        self.on_evaluation = on_evaluation

    def check_time(self):
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            raise _Stop("time_budget")

    def offer(self, candidate):
        """Keep ``candidate`` if it is admissible and cheaper; return whether kept."""
        if self.on_evaluation:
            self.on_evaluation()
        if self.require_feasible and not candidate.feasibility.ok:
            return False
        if candidate.cost < self.best.cost * (1.0 - _RELATIVE_GAIN):
            self.best = candidate
            return True
        return False


def optimize_motion_law(evaluator, base, nodes=11, iterations=50, initial_step=0.25,
                        min_step=1e-3, deadline=None, on_evaluation=None):
    """Pattern search on the interior node values of a ``nodes`` law, on a fixed path.

    The end values stay 0 and 1 and the law stays at rest at both ends (the spline is
    clamped); a candidate that is not monotone is rejected, as is one that breaks a
    joint limit when the starting law kept them.

    Parameters
    ----------
    evaluator : Evaluator
    base : Evaluation
        The path (its IK solutions) to fit the law to: the initial path in case B.
    nodes : int
        Number of nodes, ends included; the start samples the evaluator's law there.

    Returns
    -------
    best : Evaluation
        The base path under the best law found (``best.trajectory.motion_law``).
    history : list of float
        Cost after each sweep, first the starting cost.
    """
    law = nodes_from(evaluator.motion_law, nodes)
    start = evaluator.evaluate_motion_law(law, base)
    search = _Search(start, deadline, start.feasibility.ok, on_evaluation)
    spacing = 1.0 / (nodes - 1)
    steps = np.full(nodes - 2, initial_step * spacing)
    history = [start.cost]
    try:
        for _ in range(iterations):
            improved = False
            for k in range(nodes - 2):
                for sign in (+1.0, -1.0):
                    search.check_time()
                    values = search.best.trajectory.motion_law.values.copy()
                    values[k + 1] = np.clip(values[k + 1] + sign * steps[k], 0.0, 1.0)
                    try:
                        candidate_law = Nodes(law.duration, values)
                    except DrakeRelaxError:
                        continue  # not monotone
                    if search.offer(evaluator.evaluate_motion_law(candidate_law, base)):
                        improved = True
                        break
            history.append(search.best.cost)
            if not improved:
                steps *= 0.5
                if np.all(steps < min_step * spacing):
                    break
    except _Stop:
        pass
    return search.best, history


def _move(search, evaluator, volume, i, j, step, repeat):
    """Try u_ij += step (projected); when it lowers the cost keep it and, with
    ``repeat``, take the same step again while that keeps paying (a pattern move).
    Return the number of moves kept."""
    kept = 0
    while True:
        search.check_time()
        u = [u_k.copy() for u_k in search.best.u]
        u[i][j] += step
        u[i] = volume.project(u[i])
        if np.array_equal(u[i], search.best.u[i]):
            return kept  # already on the boundary in that direction
        try:
            candidate = evaluator.evaluate(u, base=search.best)
        except DrakeRelaxError:
            return kept  # unreachable pose or degenerate path: reject
        if not search.offer(candidate):
            return kept
        kept += 1
        if not repeat:
            return kept


def optimize(scenario, iterations=None, time_budget_s=None, callback=None,
             initial_step=None, min_step=None, progress=None, repeat_moves=None):
    """Relax the path of a scenario: the rubber-band pattern search of the paper.

    Parameters
    ----------
    scenario : Scenario
    iterations : int, optional
        Number of sweeps over all via-volumes (default: the scenario's).
    time_budget_s : float, optional
        Wall-time budget for the whole run, motion-law search included.
    callback : callable, optional
        ``callback(result)`` after every sweep with the intermediate :class:`Result`;
        it may raise ``StopIteration`` to stop (the best so far is returned).
    initial_step, min_step : float, optional
        Override the scenario's optimiser settings (fractions of coordinate ranges).
    repeat_moves : bool, optional
        After a move that lowers the cost, take the same step again while it keeps
        paying (default: the scenario's, true). False is Algorithm 1 to the letter: at
        most one move per coordinate and sweep.
    progress : callable, optional
        ``progress(sweeps_done, cost)``, for progress bars.

    Returns
    -------
    Result
        Never worse than the initial path.

    Raises
    ------
    IKError
        When a via-point of the *initial* path is unreachable.
    """
    settings = scenario.optimizer
    iterations = settings.iterations if iterations is None else int(iterations)
    budget = settings.time_budget_s if time_budget_s is None else time_budget_s
    initial_step = settings.initial_step if initial_step is None else initial_step
    min_step = settings.min_step if min_step is None else min_step
    repeat_moves = settings.repeat_moves if repeat_moves is None else repeat_moves
    started = time.perf_counter()
    deadline = started + budget if budget else None

    evaluator = Evaluator(scenario.robot, scenario.volumes, scenario.motion_law,
                          scenario.cost, scenario.sample_rate_hz, scenario.q_seed)
    initial = evaluator.initial()
    initial_law = scenario.motion_law
    law_history = None
    stopped_by = "iterations"
    if settings.motion_law is not None:
        m = settings.motion_law
        try:
            best_law, law_history = optimize_motion_law(
                evaluator, initial, m.nodes, m.iterations, m.initial_step, min_step, deadline)
        except KeyboardInterrupt:
            best_law, law_history, stopped_by = initial, [initial.cost], "interrupted"
        evaluator.motion_law = best_law.trajectory.motion_law
        initial = best_law  # case B relaxes the path under the optimised law
        iterations = 0 if stopped_by == "interrupted" else iterations

    search = _Search(initial, deadline, initial.feasibility.ok)
    volumes = scenario.volumes
    ranges = [v.upper - v.lower for v in volumes]
    steps = [initial_step * r for r in ranges]
    history = [initial.cost]

    def result():
        return _result(scenario, evaluator, initial, search.best, history, started,
                       stopped_by, initial_law, law_history)

    try:
        for sweep in range(iterations):
            improved = False
            for i, volume in enumerate(volumes):
                for j in range(volume.num_parameters):
                    if steps[i][j] < min_step * ranges[i][j] or ranges[i][j] == 0:
                        continue
                    for sign in (+1.0, -1.0):
                        moved = _move(search, evaluator, volume, i, j, sign * steps[i][j],
                                      repeat_moves)
                        if moved:
                            improved = True
                            break
            history.append(search.best.cost)
            if progress:
                progress(sweep + 1, search.best.cost)
            if callback:
                callback(result())
            if not improved:
                steps = [s * 0.5 for s in steps]
                if all(np.all((s < min_step * r) | (r == 0)) for s, r in zip(steps, ranges)):
                    stopped_by = "min_step"
                    break
    except _Stop as stop:
        stopped_by = stop.reason
    except StopIteration:
        stopped_by = "callback"
    except KeyboardInterrupt:
        stopped_by = "interrupted"
    final = result()
    # Once, on the final result only (never inside the search): ~30 ms per path.
    final.envelope = _envelope(scenario.robot, final.trajectory)
    final.initial_envelope = _envelope(scenario.robot, final.initial_trajectory)
    return final


def _envelope(robot, trajectory):
    """The speed envelope (toppra) of a trajectory; None when it cannot be computed."""
    try:
        return trajectory_envelope(trajectory, robot.velocity_limits, robot.acceleration_limits)
    except DrakeRelaxError:
        return None


def _result(scenario, evaluator, initial, best, history, started, stopped_by, initial_law,
            law_history):
    robot, volumes = scenario.robot, scenario.volumes
    return Result(
        scenario=scenario.name, cost_name=scenario.cost_name, units=scenario.units,
        initial_cost=history[0],
        cost=best.cost, history=list(history), iterations=len(history) - 1,
        evaluations=evaluator.evaluations, wall_time_s=time.perf_counter() - started,
        trajectory=best.trajectory, via_points=via_points_of(robot, volumes, best),
        feasibility=best.feasibility, duration_s=best.trajectory.duration,
        sample_rate_hz=scenario.sample_rate_hz, stopped_by=stopped_by,
        initial_trajectory=initial.trajectory,
        initial_via_points=via_points_of(robot, volumes, initial),
        initial_feasibility=initial.feasibility,
        motion_law=best.trajectory.motion_law, initial_motion_law=initial_law,
        motion_law_history=law_history, ik_solves=evaluator.ik_solves,
        scenario_object=scenario)
