"""Building the problem from the schema values: robot, via-volumes, motion law, cost and
settings, checked, as a :class:`Scenario`; and the loaders of files and bundled names.
"""

import dataclasses
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw

from drakerelax._validate import vector3
from drakerelax.costs import COSTS
from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.motion import MOTION_LAW_TYPES
from drakerelax.robot import Robot, models_dir, resolve_model
from drakerelax.scenario.schema import OptimizerSpec
from drakerelax.scenario.settings import check_optimizer
from drakerelax.scenario.shorthands import expand
from drakerelax.scenario.yaml_checks import load_spec, parse_spec
from drakerelax.volumes import VOLUME_TYPES


def _one_of(spec, where):
    chosen = [f.name for f in dataclasses.fields(spec) if getattr(spec, f.name) is not None]
    if len(chosen) != 1:
        names = ", ".join(f.name for f in dataclasses.fields(spec))
        raise ScenarioError(
            f"{where}: set exactly one of {names}"
            + (f" (got {', '.join(chosen)})" if chosen else "")
        )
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
        # An s_curve law comes unbound: the evaluator gives it the nominal path length.
        return MOTION_LAW_TYPES[kind].from_spec(values)
    except DrakeRelaxError as error:
        raise ScenarioError(str(error)) from None


def build_robot(spec, base_dir):
    r = spec.robot
    if not r.model:
        raise ScenarioError("robot.model: missing (a file path or package:// URL)")
    if not r.tool_frame:
        raise ScenarioError("robot.tool_frame: missing")
    X_WB = RigidTransform(
        RollPitchYaw(np.radians(_vec3(r.base_rpy_deg, "robot.base_rpy_deg"))),
        _vec3(r.base_position, "robot.base_position"),
    )
    try:
        robot = Robot(
            resolve_model(r.model, base_dir), r.tool_frame, r.base_frame, X_WB=X_WB, ik=r.ik
        )
        if r.acceleration_limits is not None:
            robot.acceleration_limits = robot.check_joint_vector(
                "robot.acceleration_limits", r.acceleration_limits, positive=True
            )
        if r.jerk_limits is not None:
            robot.jerk_limits = robot.check_joint_vector(
                "robot.jerk_limits", r.jerk_limits, positive=True
            )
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
    return vector3(v, where, ScenarioError)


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
        #: Folder a relative robot.model is resolved from (the YAML file's).
        self.base_dir = Path(base_dir)
        self.name = spec.name
        if spec.cost not in COSTS:
            raise ScenarioError(f"cost: unknown cost '{spec.cost}' (known: {', '.join(COSTS)})")
        if not spec.sample_rate_hz > 0:
            raise ScenarioError(f"sample_rate_hz: must be positive, got {spec.sample_rate_hz}")
        check_optimizer(spec.optimizer)
        self.cost_name = spec.cost
        self.cost, self.units = COSTS[spec.cost]
        self.sample_rate_hz = float(spec.sample_rate_hz)
        self.optimizer = spec.optimizer
        self.volumes = build_volumes(spec)
        self.motion_law = build_motion_law(spec)
        self.robot, self.q_seed = build_robot(spec, base_dir)
        self.home = build_home(spec, self.robot)

    @classmethod
    def from_parts(
        cls,
        robot,
        q_seed,
        volumes,
        motion_law,
        name="scenario",
        cost="max_joint_jerk",
        sample_rate_hz=250.0,
        optimizer=None,
        home=None,
    ):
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
        self.base_dir = Path(".")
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
        check_optimizer(self.optimizer)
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
