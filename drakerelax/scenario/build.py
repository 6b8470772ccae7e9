"""The problem built from the schema values, as a :class:`Scenario` (the robot, the
via-volumes and the motion law come from :mod:`build_robot`, :mod:`build_volumes` and
:mod:`build_law`), and the loaders of files and bundled names.
"""

import logging
import warnings
from pathlib import Path

from drakerelax.check.limits import BOUND_KINDS, check_required, unchecked_bounds
from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.evaluation.costs import COSTS
from drakerelax.limits import one_line, quote
from drakerelax.robot import PACKAGE_NAME, models_dir
from drakerelax.scenario.build_law import build_motion_law, check_samples
from drakerelax.scenario.build_robot import (  # noqa: F401 - the bounds, re-exported
    MAX_PLACEMENT_SAMPLES,
    PLACEMENT_OBJECTIVES,
    build_base_region,
    build_clearance,
    build_home,
    build_robot,
    check_placement,
)
from drakerelax.scenario.build_volumes import build_volumes
from drakerelax.scenario.describe import scenario_repr
from drakerelax.scenario.schema import OptimizerSpec
from drakerelax.scenario.settings import check_optimizer
from drakerelax.scenario.sweep import MAX_SWEEP_VALUES, check_sweep, sweep_variants
from drakerelax.scenario.yaml_checks import load_spec, parse_spec

__all__ = [
    "MAX_PLACEMENT_SAMPLES",
    "MAX_SWEEP_VALUES",
    "PLACEMENT_OBJECTIVES",
    "Scenario",
    "build_motion_law",
    "build_robot",
    "build_volumes",
    "bundled_scenario",
    "check_samples",
    "load_scenario",
    "scenario_from_yaml",
    "scenario_path",
    "sweep_variants",
]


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

    __repr__ = scenario_repr

    def _bounds(self, require):
        #: Bounds that no joint has (["acceleration"] for a URDF without the scenario's
        #: robot.acceleration_limits): the result is not checked against them, and says so.
        self.unchecked = unchecked_bounds(self.robot)
        #: ``feasibility.require``: bounds that must be checked (unchecked: an error).
        self.require = check_required(require, self.unchecked)

    def require_every_bound(self, where="--strict"):
        """Raise ScenarioError (naming ``where``) when any joint bound is unchecked."""
        check_required(BOUND_KINDS, self.unchecked, where)

    def _redundancy(self, spec, ik="auto"):
        #: One line on a redundant arm's searched joint (robot.redundancy), or None.
        self.redundancy_note = None
        if spec is not None:
            from drakerelax.scenario.redundancy import redundant_volumes

            self.volumes, self.redundancy_note = redundant_volumes(
                self.robot, self.volumes, self.q_seed, spec, ik
            )

    def _choose_seed(self):
        """Without ``robot.q_seed``: the cheapest IK branch that completes the chain."""
        self.seed_choice = self.seed_note = None
        if self.q_seed is not None:
            return
        from drakerelax.scenario.seed import choose_branch, seed_branches

        branches = seed_branches(
            self.robot, self.volumes, self.motion_law, self.cost, self.sample_rate_hz,
            getattr(self, "clearance", None),
        )  # fmt: skip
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
    return bundled_scenario(text)  # a bare name: a bundled scenario, or the list of them


def scenario_from_yaml(text, base_dir="."):
    """Load a scenario from YAML text (model paths relative to ``base_dir``)."""
    return _quietly(lambda: Scenario(parse_spec(text), base_dir=base_dir))


def bundled_scenario(name):
    """Path of a case-study scenario shipped in the package (``carm_case_a`` …)."""
    path = models_dir() / "scenarios" / f"{name}.yaml"
    if not path.is_file():
        available = sorted(p.stem for p in (models_dir() / "scenarios").glob("*.yaml"))
        raise ScenarioError(
            f"{quote(str(name))}: no such file, and no bundled scenario of that name "
            f"(bundled: {', '.join(available)})"
        )
    return path
