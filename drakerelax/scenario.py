"""Scenario files: the YAML schema as dataclasses, loading, validation and expansion.

The dataclasses below *are* the schema (as in RussTedrake/manipulation): Drake's
``yaml_load_typed`` loads a file straight into them. Before that, the raw YAML is walked
against the same dataclasses so that an unknown key or a wrong type is reported as one
line naming the key (``path[3].truncated_cone.apex: expected 3 numbers``), which Drake's
own messages do not do.

Each ``path`` entry names exactly one volume type, or the ``cone_arc`` shorthand that
expands into a list of truncated cones around an isocenter; :func:`expand` writes the
explicit list, which loads again to the same scenario.
"""

import dataclasses
import math
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np
from pydrake.common.yaml import yaml_dump_typed, yaml_load, yaml_load_typed
from pydrake.math import RigidTransform, RollPitchYaw

from drakerelax.costs import COSTS
from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.motion_laws import MinimumJerk, Nodes, Trapezoidal
from drakerelax.s_curve import SCurve
from drakerelax.robot import Robot, models_dir, resolve_model
from drakerelax.volumes import VOLUME_TYPES


# --- the schema -------------------------------------------------------------------------
@dataclass
class RobotSpec:
    """The robot and its IK branch."""
    model: str = ""                        #: file path (relative to the YAML) or package:// URL
    base_frame: str = "base_link"          #: welded to the world
    tool_frame: str = ""                   #: G; +z is the approach axis
    q_seed: list[float] = field(default_factory=list)  #: IK warm start of via-point 0
    acceleration_limits: Optional[list[float]] = None  #: rad/s², when the model has none
    jerk_limits: Optional[list[float]] = None  #: rad/s³, for the approach/retract moves
    home: Optional[list[float]] = None     #: rest configuration for approach/retract moves
    base_position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    base_rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class TruncatedConeSpec:
    apex: list[float] = field(default_factory=list)
    nominal: list[float] = field(default_factory=list)
    distance_tolerance: float = 0.0
    angle_tolerance_deg: float = 0.0
    x_hint: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.0])
    roll_tolerance_deg: float = 0.0


@dataclass
class PoseBallSpec:
    position: list[float] = field(default_factory=list)
    rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    radius: float = 0.0
    axis_tolerance_deg: float = 0.0
    roll_tolerance_deg: float = 0.0


@dataclass
class FixedPoseSpec:
    position: list[float] = field(default_factory=list)
    rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class ConeArcSpec:
    """Truncated cones every ``step_deg`` on a circle around ``isocenter``.

    The circle lies in the plane ⟂ ``axis``; angle 0 is ``zero_direction`` from the
    isocenter, positive angles turn right-handed about ``axis``. Each cone's apex is the
    isocenter, so the approach axis passes through it.
    """
    isocenter: list[float] = field(default_factory=list)
    radius: float = 0.0
    start_deg: float = 0.0
    stop_deg: float = 0.0
    step_deg: float = 0.0
    axis: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.0])
    zero_direction: list[float] = field(default_factory=lambda: [0.0, 0.0, -1.0])
    distance_tolerance: float = 0.0
    angle_tolerance_deg: float = 0.0
    x_hint: Optional[list[float]] = None   #: default: the arc's axis
    roll_tolerance_deg: float = 0.0


@dataclass
class PathEntry:
    """One via-volume (or, for ``cone_arc``, a run of them): set exactly one key."""
    truncated_cone: Optional[TruncatedConeSpec] = None
    pose_ball: Optional[PoseBallSpec] = None
    fixed_pose: Optional[FixedPoseSpec] = None
    cone_arc: Optional[ConeArcSpec] = None


@dataclass
class TrapezoidalSpec:
    duration: float = 0.0
    accel_fraction: float = 0.2
    nodes: int = 11


@dataclass
class MinimumJerkSpec:
    duration: float = 0.0


@dataclass
class NodesSpec:
    duration: float = 0.0
    values: list[float] = field(default_factory=list)


@dataclass
class SCurveSpec:
    """Jerk-limited law (ruckig) with tool-point limits, stretched to ``duration``."""
    duration: float = 0.0
    max_speed: float = 0.0          #: m/s along the tool path
    max_acceleration: float = 0.0   #: m/s²
    max_jerk: float = 0.0           #: m/s³


@dataclass
class MotionLawSpec:
    """The motion law: set exactly one key."""
    trapezoidal: Optional[TrapezoidalSpec] = None
    minimum_jerk: Optional[MinimumJerkSpec] = None
    nodes: Optional[NodesSpec] = None
    s_curve: Optional[SCurveSpec] = None


@dataclass
class MotionLawSearchSpec:
    """Case B: optimise the law's node values on the initial path before relaxing it."""
    nodes: int = 11
    iterations: int = 50
    initial_step: float = 0.25   #: fraction of the nominal node spacing 1/(nodes−1)


@dataclass
class OptimizerSpec:
    iterations: int = 10
    initial_step: float = 0.25              #: fraction of each coordinate's range
    min_step: float = 1e-3                  #: fraction of the range at which to stop
    repeat_moves: bool = True               #: repeat a kept move while it pays
    time_budget_s: Optional[float] = None
    motion_law: Optional[MotionLawSearchSpec] = None


@dataclass
class ScenarioSpec:
    name: str = "scenario"
    robot: RobotSpec = field(default_factory=RobotSpec)
    path: list[PathEntry] = field(default_factory=list)
    motion_law: MotionLawSpec = field(default_factory=MotionLawSpec)
    cost: str = "max_joint_jerk"
    sample_rate_hz: float = 250.0
    optimizer: OptimizerSpec = field(default_factory=OptimizerSpec)


# --- locating YAML errors ------------------------------------------------------------------
def _type_name(tp):
    origin = typing.get_origin(tp)
    if origin is list:
        return f"a list of {_type_name(typing.get_args(tp)[0])}s"
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    return {float: "number", int: "integer", str: "string", bool: "boolean"}.get(tp, str(tp))


def _check_node(tp, node, where):
    """Raise ScenarioError naming ``where`` if ``node`` does not fit type ``tp``."""
    origin = typing.get_origin(tp)
    if origin is typing.Union:
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if node is None:
            return
        return _check_node(args[0], node, where)
    if dataclasses.is_dataclass(tp):
        if not isinstance(node, dict):
            raise ScenarioError(f"{where}: expected a mapping, got {node!r}")
        fields = {f.name: f for f in dataclasses.fields(tp)}
        for key in node:
            if key not in fields:
                raise ScenarioError(f"{_join(where, key)}: unknown key (known: "
                                    f"{', '.join(fields)})")
        hints = typing.get_type_hints(tp)
        for key, value in node.items():
            _check_node(hints[key], value, _join(where, key))
        return
    if origin is list:
        if not isinstance(node, list):
            raise ScenarioError(f"{where}: expected {_type_name(tp)}, got {node!r}")
        (item,) = typing.get_args(tp)
        for k, value in enumerate(node):
            _check_node(item, value, f"{where}[{k}]")
        return
    ok = {
        float: lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
        int: lambda v: isinstance(v, int) and not isinstance(v, bool),
        str: lambda v: isinstance(v, str),
        bool: lambda v: isinstance(v, bool),
    }[tp](node)
    if not ok:
        raise ScenarioError(f"{where}: expected a {_type_name(tp)}, got {node!r}")


def _join(where, key):
    return f"{where}.{key}" if where else key


def load_spec(path):
    """Read a scenario file into a :class:`ScenarioSpec` (schema checks only)."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"scenario file not found: {path}")
    text = path.read_text()
    return parse_spec(text, where=str(path))


def parse_spec(text, where="scenario"):
    try:
        raw = yaml_load(data=text)
    except RuntimeError as error:
        raise ScenarioError(f"{where}: not valid YAML: {str(error).splitlines()[0]}") from None
    if raw is None:
        raise ScenarioError(f"{where}: the file is empty")
    _check_node(ScenarioSpec, raw, "")
    try:
        return yaml_load_typed(schema=ScenarioSpec, data=text)
    except (RuntimeError, ValueError, TypeError) as error:
        raise ScenarioError(f"{where}: {str(error).splitlines()[0]}") from None


# --- expansion of shorthands -------------------------------------------------------------
def cone_arc_volumes(arc, where="cone_arc"):
    """The explicit truncated-cone entries of a ``cone_arc`` shorthand."""
    if not arc.step_deg > 0:
        raise ScenarioError(f"{where}.step_deg: must be positive, got {arc.step_deg}")
    if not arc.radius > 0:
        raise ScenarioError(f"{where}.radius: must be positive, got {arc.radius}")
    axis = _unit3(arc.axis, f"{where}.axis")
    zero = np.asarray(arc.zero_direction, float)
    zero = zero - np.dot(zero, axis) * axis
    zero = _unit3(zero, f"{where}.zero_direction (⟂ axis)")
    count = int(round((arc.stop_deg - arc.start_deg) / arc.step_deg)) + 1
    if count < 2:
        raise ScenarioError(f"{where}: start_deg to stop_deg must span at least one step")
    center = np.asarray(arc.isocenter, float)
    x_hint = list(arc.x_hint) if arc.x_hint is not None else axis.tolist()
    entries = []
    for k in range(count):
        angle = math.radians(arc.start_deg + k * arc.step_deg)
        # Rodrigues for a vector ⟂ axis: cos·v + sin·(axis × v).
        direction = math.cos(angle) * zero + math.sin(angle) * np.cross(axis, zero)
        nominal = center + arc.radius * direction
        entries.append(PathEntry(truncated_cone=TruncatedConeSpec(
            apex=[float(v) for v in center], nominal=[float(v) for v in nominal],
            distance_tolerance=arc.distance_tolerance,
            angle_tolerance_deg=arc.angle_tolerance_deg, x_hint=x_hint,
            roll_tolerance_deg=arc.roll_tolerance_deg)))
    return entries


def _unit3(v, where):
    v = np.asarray(v, float)
    if v.shape != (3,) or not np.linalg.norm(v) > 1e-12:
        raise ScenarioError(f"{where}: expected a non-zero 3-vector")
    return v / np.linalg.norm(v)


def expand(spec):
    """A copy of ``spec`` with every shorthand written out as the explicit list."""
    path = []
    for i, entry in enumerate(spec.path):
        if entry.cone_arc is not None:
            path.extend(cone_arc_volumes(entry.cone_arc, f"path[{i}].cone_arc"))
        else:
            path.append(entry)
    return dataclasses.replace(spec, path=path)


def dump_spec(spec):
    """The scenario as YAML (loadable again)."""
    return yaml_dump_typed(spec)


# --- building the problem ---------------------------------------------------------------------
def _one_of(spec, where):
    chosen = [f.name for f in dataclasses.fields(spec) if getattr(spec, f.name) is not None]
    if len(chosen) != 1:
        names = ", ".join(f.name for f in dataclasses.fields(spec))
        raise ScenarioError(f"{where}: set exactly one of {names}"
                            + (f" (got {', '.join(chosen)})" if chosen else ""))
    return chosen[0], getattr(spec, chosen[0])


def build_volumes(spec):
    volumes = []
    for i, entry in enumerate(expand(spec).path):
        kind, values = _one_of(entry, f"path[{i}]")
        try:
            # Each *Spec's fields are its volume class's constructor arguments.
            volumes.append(VOLUME_TYPES[kind](**dataclasses.asdict(values)))
        except DrakeRelaxError as error:
            raise ScenarioError(f"path[{i}].{error}") from None
    if len(volumes) < 2:
        raise ScenarioError(f"path: needs at least 2 via-volumes, got {len(volumes)}")
    return volumes


def build_motion_law(spec):
    kind, values = _one_of(spec.motion_law, "motion_law")
    try:
        if kind == "trapezoidal":
            return Trapezoidal(values.duration, values.accel_fraction, values.nodes)
        if kind == "minimum_jerk":
            return MinimumJerk(values.duration)
        if kind == "s_curve":  # unbound: the evaluator gives it the nominal path length
            return SCurve(values.duration, values.max_speed, values.max_acceleration,
                          values.max_jerk)
        return Nodes(values.duration, values.values)
    except DrakeRelaxError as error:
        raise ScenarioError(str(error)) from None


def build_robot(spec, base_dir):
    r = spec.robot
    if not r.model:
        raise ScenarioError("robot.model: missing (a file path or package:// URL)")
    if not r.tool_frame:
        raise ScenarioError("robot.tool_frame: missing")
    X_WB = RigidTransform(RollPitchYaw(np.radians(_vec3(r.base_rpy_deg, "robot.base_rpy_deg"))),
                          _vec3(r.base_position, "robot.base_position"))
    try:
        robot = Robot(resolve_model(r.model, base_dir), r.tool_frame, r.base_frame,
                      X_WB=X_WB)
        if r.acceleration_limits is not None:
            robot.acceleration_limits = robot.check_joint_vector(
                "robot.acceleration_limits", r.acceleration_limits, positive=True)
        if r.jerk_limits is not None:
            robot.jerk_limits = robot.check_joint_vector("robot.jerk_limits", r.jerk_limits,
                                                         positive=True)
        q_seed = robot.check_joint_vector("robot.q_seed", r.q_seed)
    except DrakeRelaxError as error:
        raise ScenarioError(str(error)) from None
    if not robot.within_position_limits(q_seed):
        raise ScenarioError("robot.q_seed: outside the joint position limits")
    return robot, q_seed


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
    if len(v) != 3:
        raise ScenarioError(f"{where}: expected 3 numbers, got {len(v)}")
    return np.asarray(v, float)


class Scenario:
    """A loaded, validated scenario: robot, via-volumes, motion law and settings.

    Attributes
    ----------
    name : str
    spec : ScenarioSpec
        The schema values as read (shorthands not expanded).
    robot : Robot
    q_seed : ndarray
    home : ndarray or None
        Rest configuration of the approach and retract moves (``robot.home``).
    volumes : list of ViaVolume
    motion_law : MotionLaw
    cost_name : str
    cost : callable
    units : str
    sample_rate_hz : float
    optimizer : OptimizerSpec
    """

    def __init__(self, spec, base_dir="."):
        self.spec = spec
        self.name = spec.name
        if spec.cost not in COSTS:
            raise ScenarioError(f"cost: unknown cost '{spec.cost}' (known: "
                                f"{', '.join(COSTS)})")
        if not spec.sample_rate_hz > 0:
            raise ScenarioError(f"sample_rate_hz: must be positive, got {spec.sample_rate_hz}")
        self._check_optimizer(spec.optimizer)
        self.cost_name = spec.cost
        self.cost, self.units = COSTS[spec.cost]
        self.sample_rate_hz = float(spec.sample_rate_hz)
        self.optimizer = spec.optimizer
        self.volumes = build_volumes(spec)
        self.motion_law = build_motion_law(spec)
        self.robot, self.q_seed = build_robot(spec, base_dir)
        self.home = build_home(spec, self.robot)

    @classmethod
    def from_parts(cls, robot, q_seed, volumes, motion_law, name="scenario",
                   cost="max_joint_jerk", sample_rate_hz=250.0, optimizer=None, home=None):
        """A scenario built in Python rather than read from YAML.

        Parameters
        ----------
        robot : Robot
        q_seed : array-like, shape (nq,)
        volumes : list of ViaVolume
        motion_law : MotionLaw
        cost : str or callable
            A name from :data:`~drakerelax.costs.COSTS`, or ``cost(samples) -> float``.
        optimizer : OptimizerSpec, optional
        home : array-like, shape (nq,), optional
            Rest configuration of approach and retract moves.
        """
        self = cls.__new__(cls)
        self.spec = None
        self.name = name
        if callable(cost):
            self.cost_name = getattr(cost, "__name__", "custom")
            self.cost, self.units = cost, ""
        else:
            if cost not in COSTS:
                raise ScenarioError(f"cost: unknown cost '{cost}' (known: {', '.join(COSTS)})")
            self.cost_name = cost
            self.cost, self.units = COSTS[cost]
        if not sample_rate_hz > 0:
            raise ScenarioError(f"sample_rate_hz: must be positive, got {sample_rate_hz}")
        self.sample_rate_hz = float(sample_rate_hz)
        self.optimizer = optimizer if optimizer is not None else OptimizerSpec()
        self._check_optimizer(self.optimizer)
        if len(volumes) < 2:
            raise ScenarioError(f"path: needs at least 2 via-volumes, got {len(volumes)}")
        self.volumes = list(volumes)
        motion_law.check()
        self.motion_law = motion_law
        self.robot = robot
        try:
            self.q_seed = robot.check_joint_vector("robot.q_seed", q_seed)
            self.home = None if home is None else robot.check_joint_vector("robot.home", home)
        except DrakeRelaxError as error:
            raise ScenarioError(str(error)) from None
        return self

    @staticmethod
    def _check_optimizer(o):
        if o.iterations < 0:
            raise ScenarioError(f"optimizer.iterations: must be ≥ 0, got {o.iterations}")
        if not 0 < o.initial_step <= 1:
            raise ScenarioError(f"optimizer.initial_step: must be in (0, 1], got {o.initial_step}")
        if not o.min_step > 0:
            raise ScenarioError(f"optimizer.min_step: must be positive, got {o.min_step}")
        if o.time_budget_s is not None and not o.time_budget_s > 0:
            raise ScenarioError(f"optimizer.time_budget_s: must be positive, got {o.time_budget_s}")
        m = o.motion_law
        if m is not None:
            if m.nodes < 3:
                raise ScenarioError(f"optimizer.motion_law.nodes: must be ≥ 3, got {m.nodes}")
            if m.iterations < 0:
                raise ScenarioError("optimizer.motion_law.iterations: must be ≥ 0")
            if not 0 < m.initial_step <= 1:
                raise ScenarioError("optimizer.motion_law.initial_step: must be in (0, 1]")


def load_scenario(path):
    """Load and validate a scenario file.

    Parameters
    ----------
    path : str or Path
        A YAML file; a relative ``robot.model`` is taken relative to its folder.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        With a one-line message naming the key or via-point at fault.
    """
    path = Path(path)
    return Scenario(load_spec(path), base_dir=path.resolve().parent)


def scenario_from_yaml(text, base_dir="."):
    """Load a scenario from YAML text (model paths relative to ``base_dir``)."""
    return Scenario(parse_spec(text), base_dir=base_dir)


def bundled_scenario(name):
    """Path of a case-study scenario shipped in the package (``carm_case_a`` …)."""
    path = models_dir() / "scenarios" / f"{name}.yaml"
    if not path.is_file():
        available = sorted(p.stem for p in (models_dir() / "scenarios").glob("*.yaml"))
        raise ScenarioError(f"no bundled scenario '{name}' (available: {', '.join(available)})")
    return path
