"""Base placement search: where should the robot stand so that the task runs smoothest,
or fastest?

A scenario with ``robot.base_region`` (a box of base positions and a yaw range, world
frame) and ``placement: {samples, objective, seed}`` is searched in four steps:

1. **Sample** the region with a scrambled, seeded Halton sequence (any count keeps its
   low discrepancy, unlike Sobol's powers of two); the file's own base pose comes first
   when it lies in the region (the *reference*, today's placement).
2. **Screen** each pose cheaply: the nominal path must be reachable by IK and keep the
   joint position limits and, when the scenario keeps a clearance, the obstacles'
   clearance. Speed limits are not screened: relaxing the path is what lowers them.
3. **Optimise** the survivors with the default search (``minimax``) under a modest
   budget (``placement.max_evaluations`` evaluations each).
4. **Refine** around the best by a pattern search over the free coordinates of the pose
   (x, y, z, yaw): ± one step on each, the best improvement taken, the step halved when
   none improves (``placement.refine_rounds`` halvings); each inner search is warm-started
   from the incumbent's via-volume parameters when they are reachable and cheaper there
   than the nominal path (the volumes live in the world frame, so they mean the same
   path at every pose).

The objectives: ``cost`` (the optimised cost; feasible poses first), ``min_duration``
(the shortest duration at which the law's shape keeps every joint limit on the
optimised path: T × the speed-envelope margin) and ``both`` (that duration rounded up to
0.1 s, ties broken by the cost). For ``min_duration`` and ``both`` the chosen scenario's
law gets that duration, rounded up to 0.1 s, checked on the chosen path (lengthened by
0.1 s until it passes) and optimised once more at it.

Every pose is an independent task for a ``concurrent.futures``-style executor (a Dask
``Client`` or ``LocalCluster`` included): the task ships the placed scenario as YAML
text and rebuilds it in the worker, since Drake objects do not pickle; without an
executor the tasks run here, one after the other, with the same results.
"""

from drakerelax.search.placement.poses import (
    Placement,
    SequentialExecutor,
    as_executor,
    placed_spec,
    region_samples,
    round_up_duration,
    score,
    with_absolute_model,
)
from drakerelax.search.placement.result import PlacementResult
from drakerelax.search.placement.screen import check_path_at, evaluate_placement
from drakerelax.search.placement.search import place

__all__ = [
    "Placement",
    "PlacementResult",
    "SequentialExecutor",
    "as_executor",
    "check_path_at",
    "evaluate_placement",
    "place",
    "placed_spec",
    "region_samples",
    "round_up_duration",
    "score",
    "with_absolute_model",
]
