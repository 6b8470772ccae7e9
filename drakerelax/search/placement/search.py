"""The placement search itself (:func:`place`): sample, screen and optimise every pose
on the executor, refine around the best, and optimise the chosen scenario once more."""

import copy
import time

import numpy as np

from drakerelax.errors import ScenarioError
from drakerelax.scenario.build_robot import check_placement_seed
from drakerelax.search.placement.poses import (
    DURATION_STEP,
    Placement,
    SequentialExecutor,
    as_executor,
    distinct_poses,
    placed_spec,
    region_samples,
    round_up_duration,
    score,
    submit_all,
)
from drakerelax.search.placement.refine import refine
from drakerelax.search.placement.result import PlacementResult
from drakerelax.search.placement.screen import check_path_at
from drakerelax.search.warm_start import StartPoint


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
    check_placement_seed(settings.seed)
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
        poses, stages = distinct_poses(poses, stages)
        if len(poses) == 1 and settings.samples > 1:
            notes.append("placement: robot.base_region holds a single pose; it was run once")
        outcomes = submit_all(executor, [task(p) for p in poses])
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
        best = refine(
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
        # The chosen pose's searched path continues (a warm start), not a cold rerun.
        searched = StartPoint(
            u=[np.asarray(v, float) for v in best.u],
            q=None,
            law_values=None,
            source=f"placement {best.index}",
        )
        result = optimize(
            final,
            executor=None if isinstance(executor, SequentialExecutor) else executor,
            start=searched,
        )
        if not result.feasible:
            notes.append(
                f"placement: the optimisation of the chosen scenario at T = {duration:g} s "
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
