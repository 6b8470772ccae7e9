"""The scenario schema: dataclasses that Drake's ``yaml_load_typed`` loads a file into
(as in RussTedrake/manipulation), with a comment per field.

The one-of entries are built from the registries: ``PathEntry`` has one optional field
per volume type of :data:`~drakerelax.volumes.VOLUME_TYPES` (its ``Spec``) and per
shorthand of :data:`SHORTHANDS`; ``MotionLawSpec`` one per law of
:data:`~drakerelax.motion.MOTION_LAW_TYPES`. A new volume type or law therefore needs
no change here.
"""

import dataclasses
from dataclasses import dataclass, field
from typing import Optional

from drakerelax.motion import MOTION_LAW_TYPES
from drakerelax.robot.obstacles import OBSTACLE_TYPES
from drakerelax.volumes import VOLUME_TYPES


@dataclass
class BaseRegionSpec:
    """``robot.base_region``: where the base may stand, for the placement search (world
    frame). A coordinate whose min equals its max is fixed."""

    position_min: list[float] = field(default_factory=list)  #: m, [x, y, z]
    position_max: list[float] = field(default_factory=list)  #: m, [x, y, z]
    yaw_deg: list[float] = field(default_factory=lambda: [0.0, 0.0])  #: [min, max], about z


@dataclass
class ToolSpec:
    """``robot.tool``: a tool frame (and tool model) welded to a frame of the robot
    (:mod:`drakerelax.robot.tool`). Its +z is the approach axis."""

    parent: str = ""  #: the robot's frame it is welded to (e.g. tool0, flange)
    xyz: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  #: m, in parent
    rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  #: URDF fixed x, y, z
    name: str = "tcp"  #: the tool frame's name (robot.tool_frame's default)
    model: Optional[str] = None  #: a tool model (URDF/SDF/xacro), welded at parent


@dataclass
class RedundancySpec:
    """``robot.redundancy``: a redundant arm's self-motion as search coordinates. The
    joint's value at each via-point becomes one more coordinate, within ±tolerance_deg
    of its value in the seed chain (and its limits); IK solves the other joints."""

    joint: str = ""  #: the joint's name in the model
    tolerance_deg: float = 0.0  #: how far (°) it may move from the seed chain's value


@dataclass
class RobotSpec:
    """The robot and its IK branch."""

    model: str = ""  #: file path (relative to the YAML) or package:// URL; .urdf .sdf .xacro
    xacro_args: dict[str, str] = field(default_factory=dict)  #: a .xacro's <xacro:arg> values
    packages: dict[str, str] = field(default_factory=dict)  #: {name: folder}, for package://
    base_frame: str = "base_link"  #: welded to the world
    tool_frame: str = ""  #: G; +z is the approach axis (default: tool.name)
    tool: Optional[ToolSpec] = None  #: a tool frame (and model) welded to the robot
    q_seed: list[float] = field(default_factory=list)  #: IK warm start of via-point 0
    ik: str = "auto"  #: via-point IK: auto (closed form when the arm qualifies), analytic, drake
    acceleration_limits: Optional[list[float]] = None  #: rad/s², when the model has none
    jerk_limits: Optional[list[float]] = None  #: rad/s³, for the approach/retract moves
    home: Optional[list[float]] = None  #: rest configuration for approach/retract moves
    base_position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    base_rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    base_region: Optional[BaseRegionSpec] = None  #: placement search: where the base may go
    # The clearance check's spheres for collision shapes that are not spheres (boxes,
    # cylinders, meshes) reach at most this far beyond them; hand-placed spheres stay.
    sphere_tolerance: float = 0.01  #: m: generated collision spheres reach at most this beyond
    #: a 7-joint arm: one joint's value per via-point is searched (RedundancySpec)
    redundancy: Optional[RedundancySpec] = None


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
    x_hint: Optional[list[float]] = None  #: default: the arc's axis
    roll_tolerance_deg: float = 0.0


#: Shorthands of the path: entries that expand into several volumes (shorthands.py).
SHORTHANDS = {"cone_arc": ConeArcSpec}


def _one_of(name, doc, options):
    """A dataclass with one optional field per option (set exactly one in a file)."""
    cls = dataclasses.make_dataclass(
        name,
        [(key, Optional[spec], dataclasses.field(default=None)) for key, spec in options.items()],
    )
    cls.__doc__ = doc
    cls.__module__ = __name__
    return cls


PathEntry = _one_of(
    "PathEntry",
    "One via-volume (or, for a shorthand, a run of them): set exactly one key.",
    {**{kind: cls.Spec for kind, cls in VOLUME_TYPES.items()}, **SHORTHANDS},
)

MotionLawSpec = _one_of(
    "MotionLawSpec",
    "The motion law: set exactly one key.",
    {kind: cls.Spec for kind, cls in MOTION_LAW_TYPES.items()},
)


@dataclass
class MotionLawSearchSpec:
    """Optimise the law's node values: case B first, on the initial path, before the path
    is relaxed; with ``jointly``, together with the path (case C; ``minimax`` and
    ``global`` only)."""

    nodes: int = 11
    iterations: int = 50
    initial_step: float = 0.25  #: fraction of the nominal node spacing 1/(nodes−1)
    jointly: bool = False  #: optimise the nodes with the path, not before it


@dataclass
class MinimaxSettings:
    """``optimizer.minimax``: the SLP of :mod:`drakerelax.search.minimax` (steps and trust
    regions in fractions of each coordinate's range; law nodes in node spacings)."""

    iterations: int = 500  #: SLP iterations at most
    max_evaluations: int = 4000  #: evaluations at most; an analytic Jacobian counts as 8
    jacobian: str = "analytic"  #: "analytic" (exact, forward mode) or "finite_difference"
    lp_solver: str = "daqp"  #: the epigraph LPs: "daqp" (dense, proximal) or "highs" (simplex)
    trust_region: float = 0.02  #: initial half-width of the box |d| ≤ Δ
    trust_region_min: float = 1e-4  #: stop when Δ falls below this
    trust_region_max: float = 0.5
    grow: float = 2.0  #: Δ factor after a good step at the box's edge
    shrink: float = 0.4  #: Δ factor after a rejected or poor step
    fd_step: float = 1e-3  #: finite_difference: the forward-difference step
    active_fraction: float = 0.4  #: jerk peaks within this fraction of the max start the LP
    limit_fraction: float = 0.1  #: limit samples this close to a bound are linearised
    gain_floor: float = 1e-3  #: stop when the relative gain over gain_window iterations ...
    gain_window: int = 6  #: ... falls below gain_floor
    branch_tol: float = 0.3  #: finite_difference, rad: a larger jump of a via q is a branch flip
    max_rounds: int = 20  #: constraint-generation rounds of one LP
    rows_per_round: int = 200  #: jerk rows added per round
    recoveries: int = 2  #: on a collapsed trust region, re-linearise this many times ...
    recovery_fd_factor: float = 0.25  #: ... finite_difference: with the FD step times this


@dataclass
class GlobalSettings:
    """``optimizer.global_search``: the ``global`` method, a global layer over ``minimax``
    (whose settings, ``optimizer.minimax``, it uses for each local run)."""

    strategy: str = "basin_hopping"  #: basin_hopping, branches, restarts (multi-start) or cma
    restarts: int = 3  #: random starts besides the nominal one
    shrink: float = 0.5  #: random starts: the parameter sets scaled by this about u = 0
    seed: int = 0  #: random starts, hops and CMA-ES are seeded: runs are reproducible
    max_evaluations: int = 60000  #: over all local runs (an analytic Jacobian counts as 8)
    redraws: int = 4  #: a start that breaks a limit is redrawn (closer in) this often
    hop_min: float = 0.05  #: basin hopping: perturbation, in fractions of each range ...
    hop_max: float = 0.25  #: ... drawn per hop between hop_min and hop_max
    hop_evaluations: int = 1500  #: basin hopping: evaluations of one hop's minimax at most
    hop_batch: int = 0  #: basin hopping: hops per round on an executor (0: 1, or 4 with one)
    max_branches: int = 8  #: branches: IK branches optimised at most
    cma_sigma: float = 0.25  #: CMA-ES initial step, in fractions of each range
    cma_population: int = 0  #: CMA-ES population (0: its default, 4 + 3 ln n)
    polish: bool = True  #: CMA-ES: finish with one minimax run from its best point


@dataclass
class OptimizerSpec:
    method: Optional[str] = None  #: rubber_band, minimax or global (default: minimax)
    iterations: int = 10  #: rubber_band: sweeps over all via-volumes
    initial_step: float = 0.25  #: rubber_band: fraction of each coordinate's range
    min_step: float = 1e-3  #: rubber_band, law search: fraction of the range to stop at
    repeat_moves: bool = True  #: rubber_band: repeat a kept move while it pays
    step_rule: str = "sweep"  #: rubber_band: "sweep" or "per_coordinate" step halving
    time_budget_s: Optional[float] = None
    motion_law: Optional[MotionLawSearchSpec] = None
    minimax: Optional[MinimaxSettings] = None
    global_search: Optional[GlobalSettings] = None


ObstacleEntry = _one_of(
    "ObstacleEntry",
    "One fixed obstacle of the workcell: set exactly one key.",
    dict(OBSTACLE_TYPES),
)


@dataclass
class ClearanceSpec:
    """``clearance``: the margin kept between the robot and the obstacles."""

    min_distance: float = 0.05  #: m, between any robot collision geometry and any obstacle
    self_collision: bool = True  #: also the robot against itself (filtered pairs excluded)
    self_min_distance: float = 0.0  #: m, the robot against itself (0: may not touch)


@dataclass
class PlacementSpec:
    """``placement``: search the base pose in ``robot.base_region``
    (:mod:`drakerelax.search.placement`)."""

    samples: int = 16  #: low-discrepancy (scrambled Halton) samples of the region
    objective: str = "cost"  #: cost, min_duration (shortest feasible T) or both
    seed: int = 0  #: the scrambling of the sequence: runs are reproducible
    max_evaluations: int = 300  #: budget of each sample's minimax run
    refine_rounds: int = 3  #: step halvings of the pattern search around the best


@dataclass
class SweepSpec:
    """``sweep``: a batch file's parameter sweep (``drakerelax batch``): one task per value
    of ``key``, a dotted key of this schema (``motion_law.trapezoidal.duration``,
    ``path[0].cone_arc.distance_tolerance``, ``robot.base_position``)."""

    key: str = ""
    values: list[float] = field(default_factory=list)  #: for a number-valued key
    vectors: list[list[float]] = field(default_factory=list)  #: for a list-valued key


@dataclass
class FeasibilitySpec:
    """``feasibility``: bounds the result must be checked against. A bound that no joint
    has (no URDF carries acceleration limits) is otherwise only reported as
    ``unchecked``; named here, it is an error."""

    require: list[str] = field(default_factory=list)  #: position, velocity, acceleration


@dataclass
class ScenarioSpec:
    name: str = "scenario"
    robot: RobotSpec = field(default_factory=RobotSpec)
    path: list[PathEntry] = field(default_factory=list)
    motion_law: MotionLawSpec = field(default_factory=MotionLawSpec)
    cost: str = "max_joint_jerk"
    sample_rate_hz: float = 250.0
    optimizer: OptimizerSpec = field(default_factory=OptimizerSpec)
    environment: list[ObstacleEntry] = field(default_factory=list)  #: fixed obstacles
    clearance: Optional[ClearanceSpec] = None  #: default with obstacles: 0.05 m, self too
    placement: Optional[PlacementSpec] = None  #: search the base pose in robot.base_region
    sweep: Optional[SweepSpec] = None  #: batch files: one task per value (drakerelax batch)
    feasibility: Optional[FeasibilitySpec] = None  #: bounds that must be checked
