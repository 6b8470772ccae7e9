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

import copy
import csv
import io as _io
import math
import time
from concurrent.futures import Future
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.limits import one_line
from drakerelax.search.core import one_blas_thread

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


@dataclass(frozen=True)
class PlacementResult:
    """What :func:`place` returns.

    Attributes
    ----------
    objective : str
    placements : list of Placement
        Every pose tried, in order (reference, samples, refinement).
    best : Placement
    reference : Placement or None
        The file's own base pose, when it lies in the region.
    spec : ScenarioSpec
        The chosen scenario: the base pose filled in and, for ``min_duration`` and
        ``both``, the law's duration set to the shortest feasible one (0.1 s steps).
    result : Result
        The optimisation of :attr:`spec` (what ``drakerelax optimize best/scenario.yaml``
        gives).
    duration_s : float
        The law's duration in :attr:`spec`.
    wall_time_s : float
    notes : list of str
    """

    scenario: object
    objective: str
    placements: list
    best: Placement
    reference: object
    spec: object
    result: object
    duration_s: float
    wall_time_s: float
    notes: list = field(default_factory=list)

    def placement_csv(self):
        """The contents of placement.csv: one row per pose tried."""
        stream = _io.StringIO()
        rows = [p.row() for p in self.placements]
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: repr(v) if isinstance(v, float) else v for k, v in row.items()})
        return stream.getvalue()

    def save(self, out_dir):
        """Write ``placement.csv`` into ``out_dir`` and the chosen scenario
        (``best/scenario.yaml``) with its optimisation's three files into ``out_dir/best``."""
        from drakerelax.io import write_atomically
        from drakerelax.scenario import dump_spec

        out_dir = Path(out_dir)
        write_atomically(out_dir / "placement.csv", self.placement_csv())
        spec = with_absolute_model(self.spec, self.scenario.base_dir)
        write_atomically(out_dir / "best" / "scenario.yaml", dump_spec(spec))
        self.result.save(out_dir / "best")
        return out_dir

    def line(self):
        """One line naming the best placement and its figures."""
        b, r = self.best, self.result
        x, y, z = b.position
        return (
            f"best base pose ({x:.3f}, {y:.3f}, {z:.3f}) m, yaw {b.yaw_deg:.1f}°: "
            f"{r.cost_name} {r.cost:.4g} {r.units} at T = {self.duration_s:g} s "
            f"({'feasible' if r.feasible else 'NOT feasible'}); shortest feasible duration "
            f"of the law's shape on its path {b.shortest_duration_s:.3f} s "
            f"(margin {b.margin:.3f} at T = {self.scenario.motion_law.duration:g} s)"
        )


def _submit_all(executor, tasks):
    """Submit ``(yaml, base_dir, budget, warm_u)`` tasks; their result dicts in order."""
    futures = [executor.submit(evaluate_placement, *task) for task in tasks]
    return [future.result() for future in futures]


def place(scenario, *, executor=None, objective=None, samples=None, seed=None, progress=None):
    """Search the base pose of a scenario with ``robot.base_region`` (module docstring).

    Parameters
    ----------
    scenario : Scenario
        Loaded from YAML (its ``spec`` is placed and shipped to the workers).
    executor : concurrent.futures.Executor, optional
        Runs the poses (a Dask ``Client`` or ``LocalCluster`` too); sequential without.
    objective, samples, seed : optional
        Override ``placement.objective``, ``placement.samples``, ``placement.seed``.
    progress : callable, optional
        ``progress(placement)`` after each pose.

    Returns
    -------
    PlacementResult

    Raises
    ------
    ScenarioError
        Without ``robot.base_region``, or when no pose of the region passes the screen.
    """
    from drakerelax.scenario import dump_spec, scenario_from_yaml
    from drakerelax.scenario.schema import PlacementSpec
    from drakerelax.search.driver import optimize

    started = time.perf_counter()
    spec = scenario.spec
    if spec is None or scenario.base_region is None:
        raise ScenarioError("robot.base_region: needed for the placement search")
    settings = copy.copy(scenario.placement or PlacementSpec())
    settings.objective = objective or settings.objective
    settings.samples = samples or settings.samples
    settings.seed = settings.seed if seed is None else seed
    objective = settings.objective
    low, high, yaw = scenario.base_region
    base_dir = str(scenario.base_dir)
    executor, close = as_executor(executor)
    placements, notes = [], []

    def task(pose, warm_u=None):
        text = dump_spec(placed_spec(spec, pose[:3], pose[3]))
        return (text, base_dir, settings.max_evaluations, warm_u)

    def record(pose, stage, values):
        values = {k: v for k, v in values.items()}
        p = Placement(
            len(placements), stage, tuple(float(v) for v in pose[:3]), float(pose[3]), **values
        )
        placements.append(p)
        if progress:
            progress(p)
        return p

    try:
        poses = list(region_samples(low, high, yaw, settings.samples, settings.seed))
        stages = ["sample"] * len(poses)
        own = np.append(np.asarray(spec.robot.base_position, float), spec.robot.base_rpy_deg[2])
        lower, upper = np.append(low, yaw[0]), np.append(high, yaw[1])
        reference = None
        if np.all(own >= lower - 1e-12) and np.all(own <= upper + 1e-12):
            poses.insert(0, own)
            stages.insert(0, "reference")
        outcomes = _submit_all(executor, [task(p) for p in poses])
        for pose, stage, values in zip(poses, stages, outcomes):
            p = record(pose, stage, values)
            if stage == "reference":
                reference = p
        best = min(placements, key=lambda p: score(p, objective))
        if not best.optimised:
            raise ScenarioError(
                f"placement: none of the {len(placements)} poses of robot.base_region passes "
                f"the screen (first: {placements[0].screen})"
            )
        best = _refine(
            best, lower, upper, settings, objective, executor, task, record, settings.samples
        )
        T0 = scenario.motion_law.duration
        duration = T0
        if objective in ("min_duration", "both"):
            duration = round_up_duration(best.shortest_duration_s)
            text = dump_spec(placed_spec(spec, best.position, best.yaw_deg))
            for _ in range(20):  # the margin is a sampled figure: check it on the grid
                feasibility = check_path_at(text, base_dir, best.u, duration)
                if feasibility is None:
                    notes.append("placement: the chosen path could not be re-checked (IK)")
                    break
                if feasibility.ok:
                    break
                notes.append(f"placement: the chosen path breaks a limit at T = {duration:g} s")
                duration = round(duration + DURATION_STEP, 10)
        chosen = placed_spec(spec, best.position, best.yaw_deg, duration)
        final = scenario_from_yaml(dump_spec(chosen), base_dir)
        result = optimize(
            final, executor=None if isinstance(executor, SequentialExecutor) else executor
        )
        if not result.feasible:
            notes.append(
                f"placement: the cold optimisation of the chosen scenario at T = {duration:g} s "
                f"is not feasible ({len(result.feasibility.violations)} violations), while the "
                "searched path is"
            )
    finally:
        close()
    return PlacementResult(
        scenario,
        objective,
        placements,
        best,
        reference,
        chosen,
        result,
        duration,
        time.perf_counter() - started,
        notes,
    )


def _refine(best, lower, upper, settings, objective, executor, task, record, samples):
    """Pattern search over the free pose coordinates around ``best``: ± step on each,
    the best improvement taken, the step halved when none improves."""
    free = np.flatnonzero(upper > lower)
    if not free.size or settings.refine_rounds == 0:
        return best
    # Start at the sample spacing's half: about range / (2 · samples^(1/d)).
    step = (upper - lower) / (2.0 * max(samples, 1) ** (1.0 / free.size))
    rounds = 0
    tried = {_key(p) for p in _poses_of(best)}
    while rounds < settings.refine_rounds:
        centre = np.append(best.position, best.yaw_deg)
        candidates = []
        for k in free:
            for sign in (-1.0, 1.0):
                pose = centre.copy()
                pose[k] = np.clip(pose[k] + sign * step[k], lower[k], upper[k])
                if _key(pose) not in tried:
                    tried.add(_key(pose))
                    candidates.append(pose)
        outcomes = _submit_all(executor, [task(p, best.u) for p in candidates])
        trial = [record(p, "refine", v) for p, v in zip(candidates, outcomes)]
        better = min(trial, key=lambda p: score(p, objective), default=None)
        if better is not None and score(better, objective) < score(best, objective):
            best = better
        else:
            step = step / 2.0
            rounds += 1
    return best


def _poses_of(placement):
    return [np.append(placement.position, placement.yaw_deg)]


def _key(pose):
    return tuple(np.round(np.asarray(pose, float), 9))
