"""The placement search's poses: the sampled region, the placed scenario, one pose's
record (:class:`Placement`) and its score under an objective, and the executor the poses
run on."""

import copy
import math
from concurrent.futures import Future
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drakerelax.errors import ScenarioError

#: Violations that speeding up or slowing down the law cannot change.
HARD_KINDS = ("position", "collision")


#: Durations of the min_duration objective are rounded up to this (s).
DURATION_STEP = 0.1


class SequentialExecutor:
    """A ``concurrent.futures``-style executor that runs each task at ``submit``."""

    def submit(self, fn, *args, **kwargs):
        future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as error:  # noqa: B036 - handed to the caller by result()
            if isinstance(error, KeyboardInterrupt):
                raise
            future.set_exception(error)
        return future


def as_executor(executor):
    """``(executor, close)``: sequential for None; a Dask ``Client`` for a cluster object
    (a ``LocalCluster``); anything with ``submit`` as it is. ``close()`` closes only what
    was opened here."""
    if executor is None:
        return SequentialExecutor(), lambda: None
    if not hasattr(executor, "submit") and hasattr(executor, "scheduler_address"):
        from distributed import Client

        client = Client(executor)
        return client, client.close
    return executor, lambda: None


@dataclass(frozen=True)
class Placement:
    """One base pose tried, with its screen and its optimisation.

    Costs in the scenario's units; durations in s; ``yaw_deg`` about world z.
    """

    index: int
    stage: str  #: "reference" (the file's pose), "sample" or "refine"
    position: tuple  #: m, world frame
    yaw_deg: float
    screen: str  #: "ok", or why the pose was dropped (one line)
    initial_cost: float = math.nan  #: nominal path
    cost: float = math.nan  #: after the inner search
    feasible: bool = False  #: every limit kept at the law's duration
    hard_ok: bool = False  #: position limits and clearance kept (any duration)
    margin: float = math.nan  #: speed-envelope margin of the law on the optimised path
    shortest_duration_s: float = math.nan  #: T × margin: shortest feasible T of the shape
    min_duration_s: float = math.nan  #: toppra's time-optimal traversal of the path
    clearance_m: float = math.nan  #: least clearance excess over the margin (obstacles)
    evaluations: int = 0
    wall_time_s: float = 0.0
    warm_started: bool = False
    u: list = field(default=None, repr=False, compare=False)  #: volume parameters

    @property
    def optimised(self):
        return self.screen == "ok"

    def row(self):
        """The placement.csv row."""
        return {
            "index": self.index,
            "stage": self.stage,
            "x": self.position[0],
            "y": self.position[1],
            "z": self.position[2],
            "yaw_deg": self.yaw_deg,
            "screen": self.screen,
            "initial_cost": self.initial_cost,
            "cost": self.cost,
            "feasible": self.feasible,
            "margin": self.margin,
            "shortest_duration_s": self.shortest_duration_s,
            "min_duration_s": self.min_duration_s,
            "clearance_m": self.clearance_m,
            "evaluations": self.evaluations,
            "wall_time_s": self.wall_time_s,
            "warm_started": self.warm_started,
        }


def score(placement, objective):
    """The sort key of a placement under ``objective`` (smaller is better)."""
    if not placement.optimised:
        return (2, math.inf, math.inf)
    if objective == "cost":
        return (0 if placement.feasible else 1, placement.cost, 0.0)
    rank = 0 if placement.hard_ok and math.isfinite(placement.shortest_duration_s) else 1
    if objective == "min_duration":
        return (rank, placement.shortest_duration_s, placement.cost)
    return (rank, round_up_duration(placement.shortest_duration_s), placement.cost)


def round_up_duration(duration_s, step=DURATION_STEP):
    """``duration_s`` rounded up to a multiple of ``step`` (1e-9 s of float slack)."""
    if not math.isfinite(duration_s):
        return duration_s
    return round(math.ceil(duration_s / step - 1e-9) * step, 10)


def placed_spec(spec, position, yaw_deg, duration_s=None):
    """A copy of ``spec`` with the base at ``position`` and ``yaw_deg`` (roll and pitch
    kept), without ``base_region``, ``placement`` and ``sweep``: a plain scenario; with
    ``duration_s``, the motion law's duration too."""
    spec = copy.deepcopy(spec)
    spec.robot.base_position = [float(v) for v in position]
    rpy = list(spec.robot.base_rpy_deg)
    spec.robot.base_rpy_deg = [float(rpy[0]), float(rpy[1]), float(yaw_deg)]
    spec.robot.base_region = None
    spec.placement = None
    spec.sweep = None
    if duration_s is not None:
        set_duration(spec, duration_s)
    return spec


def with_absolute_model(spec, base_dir):
    """A copy of ``spec`` whose relative ``robot.model`` is made absolute (against
    ``base_dir``), so that the scenario loads from any folder it is saved in."""
    spec = copy.deepcopy(spec)
    model = spec.robot.model
    if model and "://" not in model and not Path(model).is_absolute():
        spec.robot.model = str((Path(base_dir) / model).resolve())
    return spec


def set_duration(spec, duration_s):
    """Set the duration of ``spec``'s motion law (whichever kind it is)."""
    for law in vars(spec.motion_law).values():
        if law is not None:
            law.duration = float(duration_s)
            return
    raise ScenarioError("motion_law: set exactly one law")


def region_samples(low, high, yaw_deg, count, seed):
    """``count`` poses ``[x, y, z, yaw_deg]`` of the region from a scrambled Halton
    sequence over its free coordinates (a coordinate with min = max stays fixed).

    Returns
    -------
    ndarray, shape (count, 4)
    """
    from scipy.stats import qmc

    lower = np.append(np.asarray(low, float), yaw_deg[0])
    upper = np.append(np.asarray(high, float), yaw_deg[1])
    free = np.flatnonzero(upper > lower)
    poses = np.tile(lower, (count, 1))
    if free.size:
        unit = qmc.Halton(d=free.size, scramble=True, seed=seed).random(count)
        poses[:, free] = lower[free] + unit * (upper[free] - lower[free])
    return poses


def distinct_poses(poses, stages):
    """``poses`` and their ``stages`` without repeats (the first kept): a region whose
    coordinates are all fixed, or a reference pose that a sample repeats, runs once."""
    seen, kept = set(), []
    for pose, stage in zip(poses, stages):
        key = tuple(np.round(np.asarray(pose, float), 9))
        if key not in seen:
            seen.add(key)
            kept.append((pose, stage))
    return [p for p, _ in kept], [s for _, s in kept]


def submit_all(executor, tasks):
    """Submit ``(yaml, base_dir, budget, warm_u)`` tasks; their result dicts in order."""
    from drakerelax.search.placement.screen import evaluate_placement

    futures = [executor.submit(evaluate_placement, *task) for task in tasks]
    return [future.result() for future in futures]
