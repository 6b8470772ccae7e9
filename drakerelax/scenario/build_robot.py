"""The robot of a scenario: its model, base, tool, limits, seed and home, the obstacles
of its workcell and the clearance to keep from them; and the base region of a placement
search."""

import math
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw

from drakerelax.errors import DrakeRelaxError, ModelError, ScenarioError, vector3
from drakerelax.limits import MIN_JOINT_LIMIT, one_line, quote
from drakerelax.robot import Robot, resolve_model
from drakerelax.robot.obstacles import check_names, obstacle
from drakerelax.robot.tool import Tool
from drakerelax.scenario.build_volumes import one_of
from drakerelax.scenario.schema import ClearanceSpec


def build_robot(spec, base_dir):
    r = spec.robot
    if not r.model:
        raise ScenarioError("robot.model: missing (a file path or package:// URL)")
    if not r.tool_frame and r.tool is None:
        raise ScenarioError("robot.tool_frame: missing (a frame of the model, or give robot.tool)")
    X_WB = RigidTransform(
        RollPitchYaw(np.radians(_vec3(r.base_rpy_deg, "robot.base_rpy_deg"))),
        _vec3(r.base_position, "robot.base_position"),
    )
    try:
        try:
            robot = Robot(
                resolve_model(r.model, base_dir),
                r.tool_frame or None,
                r.base_frame,
                X_WB=X_WB,
                # With redundancy the closed form is that of the arm with the joint
                # locked: robot.redundancy checks an "analytic" (scenario/redundancy.py).
                ik="auto" if r.redundancy is not None and r.ik == "analytic" else r.ik,
                obstacles=build_obstacles(spec),
                sphere_tolerance=r.sphere_tolerance,
                tool=build_tool(r.tool, base_dir),
                packages=build_packages(r.packages, base_dir),
                xacro_args=r.xacro_args,
            )
        except RuntimeError as error:  # Drake's own checks, past the parser
            first = str(error).strip().splitlines()[0] if str(error).strip() else "failed"
            raise ModelError(
                f"robot.model: cannot build the robot: {one_line(first, 300)}"
            ) from None
        _check_model_limits(robot)
        if r.acceleration_limits is not None:
            robot.acceleration_limits = _joint_limits(
                robot, "robot.acceleration_limits", r.acceleration_limits
            )
        if r.jerk_limits is not None:
            robot.jerk_limits = _joint_limits(robot, "robot.jerk_limits", r.jerk_limits)
        # No q_seed: None, and the Scenario picks the IK branch (drakerelax.scenario.seed).
        q_seed = robot.check_joint_vector("robot.q_seed", r.q_seed) if r.q_seed else None
    except DrakeRelaxError as error:
        raise ScenarioError(str(error)) from None
    if q_seed is not None and not robot.within_position_limits(q_seed):
        raise ScenarioError("robot.q_seed: outside the joint position limits")
    return robot, q_seed


def build_tool(spec, base_dir):
    """``robot.tool`` as a :class:`~drakerelax.robot.tool.Tool`, or None."""
    if spec is None:
        return None
    if not spec.parent:
        raise ScenarioError("robot.tool.parent: missing (the robot frame the tool is welded to)")
    if not spec.name:
        raise ScenarioError("robot.tool.name: must not be empty")
    X_PT = RigidTransform(
        RollPitchYaw(np.radians(_vec3(spec.rpy_deg, "robot.tool.rpy_deg"))),
        _vec3(spec.xyz, "robot.tool.xyz"),
    )
    model = resolve_model(spec.model, base_dir, "robot.tool.model") if spec.model else None
    return Tool(spec.parent, X_PT, spec.name, model)


def build_packages(packages, base_dir):
    """``robot.packages`` with each folder made absolute (relative to the scenario's)."""
    out = {}
    for name, folder in packages.items():
        if not name or "/" in name:
            raise ScenarioError(f"robot.packages: {quote(name)} is not a package name")
        path = Path(folder).expanduser()
        path = path if path.is_absolute() else Path(base_dir) / path
        if not path.is_dir():
            raise ScenarioError(f"robot.packages.{name}: not a folder: {path}")
        out[name] = str(path.resolve())
    return out


def build_obstacles(spec):
    """The checked obstacles of ``environment`` (one-line errors naming the entry)."""
    obstacles = []
    for i, entry in enumerate(spec.environment):
        kind, values = one_of(entry, f"environment[{i}]")
        obstacles.append(obstacle(kind, values, f"environment[{i}].{kind}"))
    check_names(obstacles)
    return obstacles


def build_clearance(spec):
    """The clearance to keep: the scenario's, or the default when it has obstacles (None
    when it has neither)."""
    if spec.clearance is None:
        return ClearanceSpec() if spec.environment else None
    c = spec.clearance
    if not (math.isfinite(c.min_distance) and 0 <= c.min_distance <= 10):
        raise ScenarioError(f"clearance.min_distance: must be in [0, 10] m, got {c.min_distance}")
    return c


def _joint_limits(robot, key, values):
    """A per-joint limit vector: positive, finite, and not below MIN_JOINT_LIMIT."""
    values = robot.check_joint_vector(key, values, positive=True)
    if np.any(values < MIN_JOINT_LIMIT):
        bad = int(np.flatnonzero(values < MIN_JOINT_LIMIT)[0])
        raise ScenarioError(
            f"{key}: value for joint {robot.joint_names[bad]} must be at least "
            f"{MIN_JOINT_LIMIT:g}, got {values[bad]:g}"
        )
    return values


def _check_model_limits(robot):
    """The model's own limits: lower ≤ upper, velocity limits not vanishingly small."""
    names = robot.joint_names
    for k in np.flatnonzero(~(robot.position_lower <= robot.position_upper)):
        raise ModelError(f"robot.model: joint {names[k]}: lower position limit above the upper")
    for key, limits in (
        ("velocity", robot.velocity_limits),
        ("acceleration", robot.acceleration_limits),
    ):
        for k in np.flatnonzero(~(limits >= MIN_JOINT_LIMIT)):
            raise ModelError(
                f"robot.model: joint {names[k]}: {key} limit {limits[k]:g} is below "
                f"{MIN_JOINT_LIMIT:g}"
            )


def build_home(spec, robot):
    """``robot.home`` as a joint vector within the position limits, or None."""
    if spec.robot.home is None:
        return None
    try:
        home = robot.check_joint_vector("robot.home", spec.robot.home)
    except DrakeRelaxError as error:
        raise ScenarioError(str(error)) from None
    if not robot.within_position_limits(home):
        raise ScenarioError("robot.home: outside the joint position limits")
    return home


def _vec3(v, where):
    return vector3(v, where, ScenarioError)


#: The objectives of the placement search (drakerelax.search.placement).
PLACEMENT_OBJECTIVES = ("cost", "min_duration", "both")
#: At most this many placement samples per file.
MAX_PLACEMENT_SAMPLES = 4096


def build_base_region(spec):
    """``robot.base_region`` checked: (position_min, position_max, yaw_deg) as arrays, or
    None."""
    region = spec.robot.base_region
    if region is None:
        return None
    low = _vec3(region.position_min, "robot.base_region.position_min")
    high = _vec3(region.position_max, "robot.base_region.position_max")
    for k in np.flatnonzero(low > high):
        raise ScenarioError(
            f"robot.base_region.position_min: {'xyz'[k]} = {low[k]:g} m is above "
            f"position_max's {high[k]:g} m"
        )
    yaw = np.asarray(region.yaw_deg, float)
    if yaw.shape != (2,):
        raise ScenarioError(
            f"robot.base_region.yaw_deg: expected [min, max], got {len(region.yaw_deg)} numbers"
        )
    if not (-180.0 <= yaw[0] <= yaw[1] <= 180.0):
        raise ScenarioError(
            f"robot.base_region.yaw_deg: need -180 ≤ min ≤ max ≤ 180, got [{yaw[0]:g}, {yaw[1]:g}]"
        )
    return low, high, yaw


def check_placement_seed(seed):
    """The Halton scrambling's seed: an integer in [0, 2³²) (numpy's seeds are ≥ 0)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise ScenarioError(f"placement.seed: must be an integer in [0, 2^32), got {quote(seed)}")
    return seed


def check_placement(spec):
    """``placement`` checked (it needs ``robot.base_region``); the spec or None. A
    ``robot.base_region`` without ``placement`` is an error: the region would be
    ignored without a word."""
    p = spec.placement
    if p is None:
        if spec.robot.base_region is not None:
            raise ScenarioError(
                "robot.base_region: given without placement: (add placement: {} to search "
                "the base pose in it, or remove base_region)"
            )
        return None
    if spec.robot.base_region is None:
        raise ScenarioError("placement: needs robot.base_region (where the base may stand)")
    if p.objective not in PLACEMENT_OBJECTIVES:
        raise ScenarioError(
            f"placement.objective: unknown objective '{p.objective}' "
            f"(known: {', '.join(PLACEMENT_OBJECTIVES)})"
        )
    if not 1 <= p.samples <= MAX_PLACEMENT_SAMPLES:
        raise ScenarioError(
            f"placement.samples: must be in [1, {MAX_PLACEMENT_SAMPLES}], got {p.samples}"
        )
    check_placement_seed(p.seed)
    if p.max_evaluations < 1:
        raise ScenarioError(f"placement.max_evaluations: must be ≥ 1, got {p.max_evaluations}")
    if not 0 <= p.refine_rounds <= 20:
        raise ScenarioError(f"placement.refine_rounds: must be in [0, 20], got {p.refine_rounds}")
    return p
