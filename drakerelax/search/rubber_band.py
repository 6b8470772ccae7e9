"""``rubber_band``: the paper's Algorithm 1, a pattern search per via-volume swept in path
order.

On each volume a pattern search moves one coordinate of its parameters at a time by
± its step, keeping a move only when the cost drops, and repeating a kept move while it
keeps paying (Hooke and Jeeves' pattern move; ``repeat_moves: false`` keeps to one move
per coordinate and sweep). Steps start at ``initial_step`` × each coordinate's range
and halve after a sweep that improved nothing. A move that leaves the volume's
parameter set is projected back onto it; a candidate whose IK fails is rejected, and so
is one that breaks a joint limit when the initial path kept them all (the paper checks
feasibility during the search, §3.2).

A local method: on the C-arm case it stops far above the optimum, because escaping the
wrist's near-singular passage needs several via-points to move together. It stays for
the paper's table.
"""

from dataclasses import dataclass

import numpy as np

from drakerelax.errors import DrakeRelaxError, StopReason


@dataclass
class RubberBandSettings:
    """Settings of :func:`rubber_band` (``optimizer.*`` in a scenario)."""

    iterations: int = 10  #: sweeps over all via-volumes
    initial_step: float = 0.25  #: fraction of each coordinate's range
    min_step: float = 1e-3  #: stop when every step is below this fraction
    repeat_moves: bool = True  #: repeat a kept move while it pays
    #: "sweep": halve every step after a sweep that improved nothing (Algorithm 1);
    #: "per_coordinate": halve each coordinate's step after a sweep in which *its*
    #: moves did not pay, so a coordinate that keeps paying keeps its stride.
    step_rule: str = "sweep"


def _move(run, evaluator, volume, i, j, step, repeat):
    """Try u_ij += step (projected); when it lowers the cost keep it and, with
    ``repeat``, take the same step again while that keeps paying (a pattern move).
    Return the number of moves kept."""
    kept = 0
    while True:
        run.check_time()
        u = [u_k.copy() for u_k in run.best.u]
        u[i][j] += step
        u[i] = volume.project(u[i])
        if np.array_equal(u[i], run.best.u[i]):
            return kept  # already on the boundary in that direction
        try:
            candidate = evaluator.evaluate(u, base=run.best)
        except DrakeRelaxError:
            return kept  # unreachable pose or degenerate path: reject
        if not run.offer(candidate):
            return kept
        kept += 1
        if not repeat:
            return kept


def rubber_band(evaluator, start, settings, run):
    """Sweep the via-volumes in path order with a pattern search on each.

    Parameters
    ----------
    evaluator : Evaluator
    start : Evaluation
    settings : RubberBandSettings
    run : Run
        Shared bookkeeping (best so far, stops, callback).

    Returns
    -------
    best : Evaluation
    history : list of float
        Cost after each sweep, first the start's.
    """
    volumes = evaluator.volumes
    ranges = [v.upper - v.lower for v in volumes]
    steps = [settings.initial_step * r for r in ranges]
    min_step = settings.min_step
    per_coordinate = settings.step_rule == "per_coordinate"
    for _ in range(settings.iterations):
        paid = [np.zeros(len(r), bool) for r in ranges]
        for i, volume in enumerate(volumes):
            for j in range(volume.num_parameters):
                if steps[i][j] < min_step * ranges[i][j] or ranges[i][j] == 0:
                    continue
                for sign in (+1.0, -1.0):
                    if _move(
                        run, evaluator, volume, i, j, sign * steps[i][j], settings.repeat_moves
                    ):
                        paid[i][j] = True
                        break
        run.end_iteration()
        if per_coordinate:
            steps = [np.where(p, s, 0.5 * s) for s, p in zip(steps, paid)]
        elif not any(p.any() for p in paid):
            steps = [s * 0.5 for s in steps]
        else:
            continue
        if all(np.all((s < min_step * r) | (r == 0)) for s, r in zip(steps, ranges)):
            run.stopped_by = StopReason.MIN_STEP
            break
    return run.best, run.history
