"""Building the problem from the schema values: robot, via-volumes, motion law, cost and
settings, checked, as a :class:`Scenario`; and the loaders of files and bundled names.
"""

import logging
import math
import warnings
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw

from drakerelax.check.limits import BOUND_KINDS, check_required, unchecked_bounds
from drakerelax.errors import DrakeRelaxError, ModelError, ScenarioError, vector3
from drakerelax.evaluation.costs import COSTS
from drakerelax.limits import MAX_SAMPLES, MIN_JOINT_LIMIT, one_line, quote
from drakerelax.robot import PACKAGE_NAME, Robot, models_dir, resolve_model
from drakerelax.robot.obstacles import check_names, obstacle
from drakerelax.scenario.path import _one_of, build_motion_law, build_volumes
from drakerelax.scenario.placement import (  # noqa: F401 (the constants: build's names)
    MAX_PLACEMENT_SAMPLES,
    PLACEMENT_OBJECTIVES,
    build_base_region,
    check_placement,
)
from drakerelax.scenario.schema import ClearanceSpec, OptimizerSpec
from drakerelax.scenario.settings import check_optimizer
from drakerelax.scenario.sweep import (  # noqa: F401 (batch imports them from here)
    MAX_SWEEP_VALUES,
    check_sweep,
    sweep_variants,
)
from drakerelax.scenario.yaml_checks import load_spec, parse_spec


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
        try:
            robot = Robot(
                resolve_model(r.model, base_dir),
                r.tool_frame,
                r.base_frame,
                X_WB=X_WB,
                # With redundancy the closed form is that of the arm with the joint
                # locked: robot.redundancy checks an "analytic" (scenario/redundancy.py).
                ik="auto" if r.redundancy is not None and r.ik == "analytic" else r.ik,
                obstacles=build_obstacles(spec),
                sphere_tolerance=r.sphere_tolerance,
            )
        except RuntimeError as error:  # Drake's own checks, past the parser
            first = str(error).strip().splitlines()[0] if str(error).strip() else "failed"
            raise ModelError(
                f"robot.model: cannot build the robot: {one_line(first, 150)}"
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


def build_obstacles(spec):
    """The checked obstacles of ``environment`` (one-line errors naming the entry)."""
    obstacles = []
    for i, entry in enumerate(spec.environment):
        kind, values = _one_of(entry, f"environment[{i}]")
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


class Scenario:
    """A loaded, validated scenario: robot, via-volumes, motion law and settings.

    Attributes
    ----------
    name : str
    spec : ScenarioSpec
        The schema values as read (shorthands not expanded).
    robot : Robot
    q_seed : ndarray
        ``robot.q_seed``, or when the file has none the first configuration of the
        cheapest IK branch whose chain reaches every via-point (:attr:`seed_choice`).
    seed_choice : Branch or None
        The branch taken when ``robot.q_seed`` was not given (``seed_note`` says which).
    seed_note : str or None
        One line saying which branch was taken, for the command line to print.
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
        check_samples(self.motion_law.duration, self.sample_rate_hz)
        #: ClearanceSpec (min_distance, self_collision) or None: no clearance check.
        self.clearance = build_clearance(spec)
        self.robot, self.q_seed = build_robot(spec, base_dir)
        self._bounds(spec.feasibility.require if spec.feasibility is not None else [])
        self.home = build_home(spec, self.robot)
        #: robot.base_region as (position_min, position_max, yaw_deg) arrays, or None.
        self.base_region = build_base_region(spec)
        self.placement = check_placement(spec)  #: PlacementSpec or None
        check_sweep(spec)
        self._choose_seed()
        self._redundancy(spec.robot.redundancy, spec.robot.ik)

    def _bounds(self, require):
        #: Bounds that no joint has (["acceleration"] for a URDF without the scenario's
        #: robot.acceleration_limits): the result is not checked against them, and says so.
        self.unchecked = unchecked_bounds(self.robot)
        #: ``feasibility.require``: bounds that must be checked (unchecked: an error).
        self.require = check_required(require, self.unchecked)

    def _redundancy(self, spec, ik="auto"):
        #: One line on a redundant arm's searched joint (robot.redundancy), or None.
        self.redundancy_note = None
        if spec is not None:
            from drakerelax.scenario.redundancy import redundant_volumes

            self.volumes, self.redundancy_note = redundant_volumes(
                self.robot, self.volumes, self.q_seed, spec, ik
            )

    def require_every_bound(self, where="--strict"):
        """Raise ScenarioError (naming ``where``) when any joint bound is unchecked."""
        check_required(BOUND_KINDS, self.unchecked, where)

    def _choose_seed(self):
        """Without ``robot.q_seed``: the cheapest IK branch that completes the chain."""
        self.seed_choice = self.seed_note = None
        if self.q_seed is not None:
            return
        from drakerelax.scenario.seed import choose_branch, seed_branches

        branches = seed_branches(
            self.robot, self.volumes, self.motion_law, self.cost, self.sample_rate_hz
        )
        robot = self.robot
        best = choose_branch(branches, robot.position_lower, robot.position_upper)
        self.seed_choice = best
        self.q_seed = best.q0
        complete = sum(b.reaches for b in branches)
        self.seed_note = (
            f"robot.q_seed: not given; took {best.label} ({complete} of {len(branches)} "
            f"IK branches reach every via-point), the lowest nominal {self.cost_name} "
            f"{best.cost:.6g} {self.units}: q_seed: [{', '.join(f'{v:.6g}' for v in best.q0)}]"
        )
        logging.getLogger("drakerelax").info(self.seed_note)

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
        clearance=None,
        require=(),
        redundancy=None,
    ):
        """A scenario built in Python rather than read from YAML.

        Parameters
        ----------
        robot : Robot
        q_seed : array-like, shape (nq,)
        volumes : list of ViaVolume
        motion_law : MotionLaw
        cost : str or callable
            A name from :data:`~drakerelax.evaluation.costs.COSTS`, or ``cost(samples) -> float``.
        optimizer : OptimizerSpec, optional
        home : array-like, shape (nq,), optional
            Rest configuration of approach and retract moves.
        clearance : ClearanceSpec, optional
            The margin to keep from the robot's obstacles (``Robot(obstacles=...)``).
        require : sequence of str
            Joint bounds that must be checked (``feasibility.require``).
        redundancy : RedundancySpec, optional
            A redundant arm's joint searched at each via-point (``robot.redundancy``).
        """
        self = cls.__new__(cls)
        self.spec = None
        self.base_dir = Path(".")
        self.clearance = clearance
        self.base_region = self.placement = None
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
        check_samples(motion_law.duration, self.sample_rate_hz)
        self.optimizer = optimizer if optimizer is not None else OptimizerSpec()
        check_optimizer(self.optimizer)
        if len(volumes) < 2:
            raise ScenarioError(f"path: needs at least 2 via-volumes, got {len(volumes)}")
        self.volumes = list(volumes)
        motion_law.check()
        self.motion_law = motion_law
        self.robot = robot
        self._bounds(require)
        try:
            self.q_seed = (
                None if q_seed is None else robot.check_joint_vector("robot.q_seed", q_seed)
            )
            self.home = None if home is None else robot.check_joint_vector("robot.home", home)
        except DrakeRelaxError as error:
            raise ScenarioError(str(error)) from None
        self._choose_seed()
        self._redundancy(redundancy, robot.ik)
        return self


def check_samples(duration, sample_rate_hz):
    """Raise ScenarioError when one trajectory would have more than MAX_SAMPLES samples."""
    samples = duration * sample_rate_hz
    if not samples <= MAX_SAMPLES:
        raise ScenarioError(
            f"sample_rate_hz: {sample_rate_hz:g} Hz × {duration:g} s = {samples:.4g} samples "
            f"per trajectory; at most {MAX_SAMPLES:,} are allowed"
        )


def _quietly(load):
    """Run ``load()``; numerical warnings reach the user only for an accepted input."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scenario = load()
    for w in caught:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno, source=w.source)
    return scenario


def load_scenario(path):
    """Load and validate a scenario file.

    Parameters
    ----------
    path : str or Path
        A YAML file (a relative ``robot.model`` is taken relative to its folder), a
        bundled scenario's name (``carm_case_a``) or ``package://drakerelax/scenarios/...``.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        With a one-line message naming the key or via-point at fault.
    """
    try:
        path = scenario_path(path)
    except DrakeRelaxError:
        raise
    except (OSError, ValueError) as error:  # a name too long, a NUL byte
        reason = getattr(error, "strerror", None) or one_line(error, 80)
        raise ScenarioError(f"scenario file {quote(str(path))}: {reason}") from None
    return _quietly(lambda: Scenario(load_spec(path), base_dir=path.resolve().parent))


def scenario_path(name):
    """The file of a scenario given as a path, a bundled name (``carm_case_a``) or a
    ``package://drakerelax/scenarios/<name>.yaml`` URL; a path that exists wins."""
    text = str(name)
    prefix = f"package://{PACKAGE_NAME}/"
    if text.startswith(prefix):
        path = models_dir() / text[len(prefix) :]
        if not path.is_file():
            raise ScenarioError(f"{text}: no such bundled file (drakerelax list shows them)")
        return path
    path = Path(text).expanduser()
    if path.is_file() or path.suffix or "/" in text or "\\" in text:
        return path
    if (models_dir() / "scenarios" / f"{text}.yaml").is_file():
        return bundled_scenario(text)
    return path


def scenario_from_yaml(text, base_dir="."):
    """Load a scenario from YAML text (model paths relative to ``base_dir``)."""
    return _quietly(lambda: Scenario(parse_spec(text), base_dir=base_dir))


def bundled_scenario(name):
    """Path of a case-study scenario shipped in the package (``carm_case_a`` …)."""
    path = models_dir() / "scenarios" / f"{name}.yaml"
    if not path.is_file():
        available = sorted(p.stem for p in (models_dir() / "scenarios").glob("*.yaml"))
        raise ScenarioError(f"no bundled scenario '{name}' (available: {', '.join(available)})")
    return path
