"""The motion-law search of the paper's case B (§4.2): a pattern search on the interior
node values of a ``nodes`` law, on a fixed path."""

from dataclasses import dataclass

import numpy as np

from drakerelax.errors import DrakeRelaxError, StopReason
from drakerelax.motion import Nodes, nodes_from
from drakerelax.search.core import Run


@dataclass
class MotionLawSearchSettings:
    """``optimizer.motion_law``: optimise the law's node values (case B: on the initial
    path, before the path is relaxed)."""

    nodes: int = 11
    iterations: int = 50
    initial_step: float = 0.25  #: fraction of the nominal node spacing 1/(nodes−1)


def optimize_motion_law(
    evaluator,
    base,
    nodes=11,
    iterations=50,
    initial_step=0.25,
    min_step=1e-3,
    deadline=None,
    on_evaluation=None,
):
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
    run = law_search(
        evaluator, base, nodes, iterations, initial_step, min_step, deadline, on_evaluation
    )
    return run.best, run.history


def law_search(
    evaluator, base, nodes, iterations, initial_step, min_step, deadline=None, on_evaluation=None
):
    """:func:`optimize_motion_law`, returning the finished :class:`Run` (with its stop
    reason)."""
    law = nodes_from(evaluator.motion_law, nodes)
    start = evaluator.evaluate_motion_law(law, base)
    run = Run(start, deadline, start.feasibility.ok, on_evaluation=on_evaluation)
    spacing = 1.0 / (nodes - 1)

    def node_search(evaluator, start, settings, run):
        steps = np.full(nodes - 2, initial_step * spacing)
        for _ in range(iterations):
            improved = False
            for k in range(nodes - 2):
                for sign in (+1.0, -1.0):
                    run.check_time()
                    values = run.best.trajectory.motion_law.values.copy()
                    values[k + 1] = np.clip(values[k + 1] + sign * steps[k], 0.0, 1.0)
                    try:
                        candidate_law = Nodes(law.duration, values)
                    except DrakeRelaxError:
                        continue  # not monotone
                    if run.offer(evaluator.evaluate_motion_law(candidate_law, base)):
                        improved = True
                        break
            run.end_iteration()
            if not improved:
                steps *= 0.5
                if np.all(steps < min_step * spacing):
                    run.stopped_by = StopReason.MIN_STEP
                    return

    run.execute(node_search, evaluator, None)
    return run
