"""Building the problem from the schema values: robot, via-volumes, motion law, cost and
settings, checked, as a :class:`Scenario`; and the loaders of files and bundled names.
"""

import copy
import dataclasses
import logging
import math
import re
import typing
import warnings
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw

from drakerelax.check.limits import BOUND_KINDS, check_required, unchecked_bounds
from drakerelax.errors import DrakeRelaxError, ModelError, ScenarioError, vector3
from drakerelax.evaluation.costs import COSTS
from drakerelax.limits import MAX_SAMPLES, MIN_JOINT_LIMIT, one_line, quote
from drakerelax.motion import MOTION_LAW_TYPES
from drakerelax.robot import PACKAGE_NAME, Robot, models_dir, resolve_model
from drakerelax.robot.obstacles import check_names, obstacle
from drakerelax.scenario.schema import ClearanceSpec, OptimizerSpec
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
    for i, entry in enumerate(spec.path):
        _one_of(entry, f"path[{i}]")  # before a shorthand hides a second key
    volumes = []
    for i, entry in enumerate(expand(spec).path):
        kind, values = _one_of(entry, f"path[{i}]")
        try:
            # Each *Spec's fields are its volume class's constructor arguments.
            arguments = {f.name: getattr(values, f.name) for f in dataclasses.fields(values)}
            volumes.append(VOLUME_TYPES[kind](**arguments))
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


#: The objectives of the placement search (drakerelax.search.placement).
PLACEMENT_OBJECTIVES = ("cost", "min_duration", "both")
#: At most this many placement samples, and sweep values, per file.
MAX_PLACEMENT_SAMPLES = 4096
MAX_SWEEP_VALUES = 1000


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


def check_placement(spec):
    """``placement`` checked (it needs ``robot.base_region``); the spec or None."""
    p = spec.placement
    if p is None:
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
    if p.max_evaluations < 1:
        raise ScenarioError(f"placement.max_evaluations: must be ≥ 1, got {p.max_evaluations}")
    if not 0 <= p.refine_rounds <= 20:
        raise ScenarioError(f"placement.refine_rounds: must be in [0, 20], got {p.refine_rounds}")
    return p


_KEY_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")


def _sweep_target(spec, key):
    """The dataclass holding the field that ``key`` names, the field's name, its type."""
    node, parts = spec, key.split(".") if key else [""]
    for depth, part in enumerate(parts):
        match = _KEY_PART.fullmatch(part)
        if match is None:
            raise ScenarioError(f"sweep.key: {quote(key)} is not a dotted key (a.b[0].c)")
        name, indices = match.group(1), [int(i) for i in re.findall(r"\d+", match.group(2))]
        if not dataclasses.is_dataclass(node) or name not in {
            f.name for f in dataclasses.fields(node)
        }:
            where = ".".join(parts[:depth]) or "the scenario"
            raise ScenarioError(f"sweep.key: {quote(key)}: {where} has no key '{name}'")
        if depth == len(parts) - 1 and not indices:
            hint = typing.get_type_hints(type(node))[name]
            return node, name, hint
        node = getattr(node, name)
        for i in indices:
            if not isinstance(node, list) or i >= len(node):
                raise ScenarioError(f"sweep.key: {quote(key)}: no entry [{i}] in {name}")
            node = node[i]
        if node is None:
            raise ScenarioError(f"sweep.key: {quote(key)}: {part} is not set in this file")
    raise ScenarioError(f"sweep.key: {quote(key)} names a list entry, not a value")


def check_sweep(spec):
    """``sweep`` checked: the key names a number (``values``) or a list of numbers
    (``vectors``) of this file; the spec or None."""
    sweep = spec.sweep
    if sweep is None:
        return None
    if not sweep.key:
        raise ScenarioError("sweep.key: missing (e.g. motion_law.trapezoidal.duration)")
    _, name, hint = _sweep_target(spec, sweep.key)
    if typing.get_origin(hint) is typing.Union:  # Optional[X]: X
        hint = next(a for a in typing.get_args(hint) if a is not type(None))
    vector = typing.get_origin(hint) is list
    given = sweep.vectors if vector else sweep.values
    other = "values" if vector else "vectors"
    if (sweep.vectors if not vector else sweep.values) or not given:
        raise ScenarioError(
            f"sweep.{'vectors' if vector else 'values'}: needed for {sweep.key} "
            f"({'a list' if vector else 'a number'}; leave sweep.{other} out)"
        )
    if hint not in (float, int) and not vector:
        raise ScenarioError(f"sweep.key: {sweep.key} is not a number or a list of numbers")
    if len(given) > MAX_SWEEP_VALUES:
        raise ScenarioError(f"sweep: {len(given)} values; at most {MAX_SWEEP_VALUES} are allowed")
    if hint is int and any(v != int(v) for v in given):
        raise ScenarioError(f"sweep.values: {sweep.key} takes whole numbers")
    return sweep


def sweep_variants(spec):
    """The scenarios of a file's ``sweep``: ``[(label, spec), ...]``, one per value, each
    without the sweep; ``[(None, spec)]`` for a file without one."""
    sweep = check_sweep(spec)
    if sweep is None:
        return [(None, spec)]
    variants = []
    for value in sweep.vectors or sweep.values:
        variant = copy.deepcopy(spec)
        variant.sweep = None
        node, name, hint = _sweep_target(variant, sweep.key)
        if isinstance(value, list):
            value = [float(v) for v in value]
            text = "[" + ",".join(f"{v:g}" for v in value) + "]"
        else:
            value = int(value) if hint is int else float(value)
            text = f"{value:g}"
        setattr(node, name, value)
        variants.append((f"{sweep.key}={text}", variant))
    return variants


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
