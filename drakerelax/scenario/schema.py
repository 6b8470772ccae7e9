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
from drakerelax.volumes import VOLUME_TYPES


@dataclass
class RobotSpec:
    """The robot and its IK branch."""

    model: str = ""  #: file path (relative to the YAML) or package:// URL
    base_frame: str = "base_link"  #: welded to the world
    tool_frame: str = ""  #: G; +z is the approach axis
    q_seed: list[float] = field(default_factory=list)  #: IK warm start of via-point 0
    acceleration_limits: Optional[list[float]] = None  #: rad/s², when the model has none
    jerk_limits: Optional[list[float]] = None  #: rad/s³, for the approach/retract moves
    home: Optional[list[float]] = None  #: rest configuration for approach/retract moves
    base_position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    base_rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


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
    """Case B: optimise the law's node values on the initial path before relaxing it."""

    nodes: int = 11
    iterations: int = 50
    initial_step: float = 0.25  #: fraction of the nominal node spacing 1/(nodes−1)


@dataclass
class OptimizerSpec:
    iterations: int = 10
    initial_step: float = 0.25  #: fraction of each coordinate's range
    min_step: float = 1e-3  #: fraction of the range at which to stop
    repeat_moves: bool = True  #: repeat a kept move while it pays
    time_budget_s: Optional[float] = None
    method: Optional[str] = None  #: search method (default: rubber_band)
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
