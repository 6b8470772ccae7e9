"""What the scenario dataclasses' type hints cannot say, key by key, for the JSON Schema
of :mod:`drakerelax.scenario.json_schema`: the names a key takes, the ranges the loader
enforces, the keys a file must give, and descriptions of fields whose dataclass comment
is missing or terse. Each entry mirrors a check of the loader (``scenario/build.py``,
``scenario/settings.py``, the volume, motion-law and obstacle constructors); keys are
``<dataclass name>.<field>``.
"""

import dataclasses
import typing

from drakerelax.limits import MAX_LAW_NODES
from drakerelax.scenario import schema
from drakerelax.scenario.settings import (
    _MAY_BE_ZERO,
    GLOBAL_STRATEGIES,
    MINIMAX_JACOBIANS,
    MINIMAX_LP_SOLVERS,
    STEP_RULES,
)

#: Names a key takes. Each mirrors a registry the schema module cannot import without the
#: robot stack (tests/test_docs.py checks each against its registry).
ENUMS = {
    "ScenarioSpec.cost": ("max_joint_jerk", "rms_joint_jerk", "max_joint_acceleration"),
    "RobotSpec.ik": ("auto", "analytic", "drake"),
    "OptimizerSpec.method": ("rubber_band", "minimax", "global"),
    "OptimizerSpec.step_rule": STEP_RULES,
    "GlobalSettings.strategy": GLOBAL_STRATEGIES,
    "MinimaxSettings.jacobian": MINIMAX_JACOBIANS,
    "MinimaxSettings.lp_solver": MINIMAX_LP_SOLVERS,
    "PlacementSpec.objective": ("cost", "min_duration", "both"),
}

#: Bounds of scenario/build.py (placement samples, sweep values) and of obstacles (m).
MAX_PLACEMENT_SAMPLES = 4096
MAX_SWEEP_VALUES = 1000
MAX_OBSTACLE_SIZE_M = 1000.0

_VEC3 = {"minItems": 3, "maxItems": 3}
_POSITIVE = {"exclusiveMinimum": 0}
_NON_NEGATIVE = {"minimum": 0}
_FRACTION = {"exclusiveMinimum": 0, "maximum": 1}
_TILT_DEG = {"exclusiveMinimum": 0, "exclusiveMaximum": 90}
_NODE_COUNT = {"minimum": 3, "maximum": MAX_LAW_NODES}
_NAME = {"minLength": 1}
_OBSTACLE = {"exclusiveMinimum": 0, "maximum": MAX_OBSTACLE_SIZE_M}

#: Per key (``Class.field``): JSON Schema keywords merged into the generated one; an
#: ``items`` entry is merged into the schema of a list's items.
RULES = {
    "ScenarioSpec.sample_rate_hz": _POSITIVE,
    "RobotSpec.model": _NAME,
    "RobotSpec.base_frame": _NAME,
    "RobotSpec.acceleration_limits": {"items": {"minimum": 1e-6}},
    "RobotSpec.jerk_limits": {"items": {"minimum": 1e-6}},
    "RobotSpec.base_position": _VEC3,
    "RobotSpec.base_rpy_deg": _VEC3,
    # xacro reads text; the loader takes a number or a boolean as it is written
    "RobotSpec.xacro_args": {"additionalProperties": {"type": ["string", "number", "boolean"]}},
    "ToolSpec.parent": _NAME,
    "ToolSpec.name": _NAME,
    "ToolSpec.xyz": _VEC3,
    "ToolSpec.rpy_deg": _VEC3,
    "RobotSpec.sphere_tolerance": {"minimum": 1e-4, "maximum": 1.0},
    "RedundancySpec.joint": _NAME,
    "RedundancySpec.tolerance_deg": {"minimum": 0, "maximum": 180},
    "FeasibilitySpec.require": {"items": {"enum": ["position", "velocity", "acceleration"]}},
    "BaseRegionSpec.position_min": _VEC3,
    "BaseRegionSpec.position_max": _VEC3,
    "BaseRegionSpec.yaw_deg": {
        "minItems": 2,
        "maxItems": 2,
        "items": {"minimum": -180, "maximum": 180},
    },
    "TruncatedConeSpec.apex": _VEC3,
    "TruncatedConeSpec.nominal": _VEC3,
    "TruncatedConeSpec.distance_tolerance": _POSITIVE,
    "TruncatedConeSpec.angle_tolerance_deg": _TILT_DEG,
    "TruncatedConeSpec.x_hint": _VEC3,
    "TruncatedConeSpec.roll_tolerance_deg": _NON_NEGATIVE,
    "PoseBallSpec.position": _VEC3,
    "PoseBallSpec.rpy_deg": _VEC3,
    "PoseBallSpec.radius": _NON_NEGATIVE,
    "PoseBallSpec.axis_tolerance_deg": {"minimum": 0, "exclusiveMaximum": 90},
    "PoseBallSpec.roll_tolerance_deg": _NON_NEGATIVE,
    "FixedPoseSpec.position": _VEC3,
    "FixedPoseSpec.rpy_deg": _VEC3,
    "ConeArcSpec.isocenter": _VEC3,
    "ConeArcSpec.radius": _POSITIVE,
    "ConeArcSpec.step_deg": _POSITIVE,
    "ConeArcSpec.axis": _VEC3,
    "ConeArcSpec.zero_direction": _VEC3,
    "ConeArcSpec.distance_tolerance": _POSITIVE,
    "ConeArcSpec.angle_tolerance_deg": _TILT_DEG,
    "ConeArcSpec.x_hint": _VEC3,
    "ConeArcSpec.roll_tolerance_deg": _NON_NEGATIVE,
    "TrapezoidalSpec.duration": _POSITIVE,
    "TrapezoidalSpec.accel_fraction": {"exclusiveMinimum": 0, "maximum": 0.5},
    "TrapezoidalSpec.nodes": _NODE_COUNT,
    "NodesSpec.duration": _POSITIVE,
    "NodesSpec.values": {"minItems": 3, "maxItems": MAX_LAW_NODES},
    "MinimumJerkSpec.duration": _POSITIVE,
    "SCurveSpec.duration": _POSITIVE,
    "SCurveSpec.max_speed": _POSITIVE,
    "SCurveSpec.max_acceleration": _POSITIVE,
    "SCurveSpec.max_jerk": _POSITIVE,
    "OptimizerSpec.iterations": _NON_NEGATIVE,
    "OptimizerSpec.initial_step": _FRACTION,
    "OptimizerSpec.min_step": _POSITIVE,
    "OptimizerSpec.time_budget_s": _POSITIVE,
    "MotionLawSearchSpec.nodes": _NODE_COUNT,
    "MotionLawSearchSpec.iterations": _NON_NEGATIVE,
    "MotionLawSearchSpec.initial_step": _FRACTION,
    "MinimaxSettings.active_fraction": _FRACTION,
    "GlobalSettings.shrink": _FRACTION,
    "ClearanceSpec.min_distance": {"minimum": 0, "maximum": 10},
    "PlacementSpec.samples": {"minimum": 1, "maximum": MAX_PLACEMENT_SAMPLES},
    "PlacementSpec.max_evaluations": {"minimum": 1},
    "PlacementSpec.refine_rounds": {"minimum": 0, "maximum": 20},
    "SweepSpec.key": _NAME,
    "SweepSpec.values": {"maxItems": MAX_SWEEP_VALUES},
    "SweepSpec.vectors": {"maxItems": MAX_SWEEP_VALUES},
    "BoxSpec.name": {"pattern": r"\S"},
    "BoxSpec.position": {**_VEC3, "items": {"minimum": -1000, "maximum": 1000}},
    "BoxSpec.rpy_deg": _VEC3,
    "BoxSpec.size": {**_VEC3, "items": _OBSTACLE},
    "CylinderSpec.name": {"pattern": r"\S"},
    "CylinderSpec.position": {**_VEC3, "items": {"minimum": -1000, "maximum": 1000}},
    "CylinderSpec.rpy_deg": _VEC3,
    "CylinderSpec.radius": _OBSTACLE,
    "CylinderSpec.length": _OBSTACLE,
    "SphereSpec.name": {"pattern": r"\S"},
    "SphereSpec.position": {**_VEC3, "items": {"minimum": -1000, "maximum": 1000}},
    "SphereSpec.radius": _OBSTACLE,
}
# minimax and global: every number positive except the few that may be zero, as
# scenario/settings.py checks them.
for _settings in (schema.MinimaxSettings, schema.GlobalSettings):
    for _f in dataclasses.fields(_settings):
        if typing.get_type_hints(_settings)[_f.name] in (int, float):
            _key = f"{_settings.__name__}.{_f.name}"
            RULES.setdefault(_key, _NON_NEGATIVE if _f.name in _MAY_BE_ZERO else _POSITIVE)

#: Keys a file must give: those whose default the loader refuses (an empty model, a zero
#: duration or tolerance), and the three sections every scenario needs.
REQUIRED = {
    "ScenarioSpec": ("robot", "path", "motion_law"),
    "RobotSpec": ("model",),  # and tool_frame or tool: the loader says so
    "ToolSpec": ("parent",),
    "RedundancySpec": ("joint",),
    "BaseRegionSpec": ("position_min", "position_max"),
    "TruncatedConeSpec": ("apex", "nominal", "distance_tolerance", "angle_tolerance_deg"),
    "PoseBallSpec": ("position",),
    "FixedPoseSpec": ("position",),
    "ConeArcSpec": (
        "isocenter",
        "radius",
        "step_deg",
        "distance_tolerance",
        "angle_tolerance_deg",
    ),
    "TrapezoidalSpec": ("duration",),
    "NodesSpec": ("duration", "values"),
    "MinimumJerkSpec": ("duration",),
    "SCurveSpec": ("duration", "max_speed", "max_acceleration", "max_jerk"),
    "SweepSpec": ("key",),
    "BoxSpec": ("name", "size"),
    "CylinderSpec": ("name", "radius", "length"),
    "SphereSpec": ("name", "radius"),
}

#: Descriptions of fields, first choice; a field without one here takes its dataclass
#: ``#:`` comment, else the docstring of the dataclass it holds.
DESCRIPTIONS = {
    "ScenarioSpec.name": "Scenario name (summary.json's `scenario`, batch task folders).",
    "ScenarioSpec.robot": "The robot model, its frames, limits and IK branch.",
    "ScenarioSpec.path": "The via-volumes in path order (at least 2 after expansion).",
    "ScenarioSpec.motion_law": "The motion law s(t) of the tool point: exactly one key.",
    "ScenarioSpec.cost": "The cost the search minimises.",
    "ScenarioSpec.sample_rate_hz": "Hz: the sample grid t = k / rate for cost and limits.",
    "ScenarioSpec.optimizer": "The search method and its settings.",
    "ScenarioSpec.environment": "Fixed obstacles in the world frame, each one key.",
    "ScenarioSpec.clearance": "m: the margin kept to the obstacles (default with obstacles:"
    " 0.05 m, self-collision checked).",
    "ScenarioSpec.placement": "Search the base pose in robot.base_region.",
    "ScenarioSpec.sweep": "Batch files: one task per value of one key (drakerelax batch).",
    "RobotSpec.base_position": "m: where base_frame stands in the world.",
    "RobotSpec.base_rpy_deg": "degrees: base_frame's orientation, URDF rpy (fixed x, y, z).",
    "ConeArcSpec.isocenter": "m: the circle's centre, every cone's apex.",
    "ConeArcSpec.radius": "m: the circle's radius (each cone's nominal distance r0).",
    "ConeArcSpec.start_deg": "degrees: angle of the first cone from zero_direction.",
    "ConeArcSpec.stop_deg": "degrees: angle of the last cone.",
    "ConeArcSpec.step_deg": "degrees: spacing of the cones.",
    "ConeArcSpec.axis": "The circle's normal; angles turn right-handed about it.",
    "ConeArcSpec.zero_direction": "Direction of angle 0 from the isocenter (made ⟂ axis).",
    "ConeArcSpec.distance_tolerance": "m: each cone's ± tolerance on the apex distance.",
    "ConeArcSpec.angle_tolerance_deg": "degrees: each cone's half-angle about the nominal.",
    "ConeArcSpec.roll_tolerance_deg": "degrees: each cone's ± roll (0: roll fixed).",
    "TruncatedConeSpec.apex": "m: the point of interest; the approach axis passes through it.",
    "TruncatedConeSpec.nominal": "m: the nominal tool position p0.",
    "TruncatedConeSpec.distance_tolerance": "m: δ, the distance to the apex stays r0 ± δ.",
    "TruncatedConeSpec.angle_tolerance_deg": "degrees: α, max angle of p − apex from p0 − apex.",
    "TruncatedConeSpec.x_hint": "The roll reference: x of G is x_hint projected ⟂ z.",
    "TruncatedConeSpec.roll_tolerance_deg": "degrees: β, roll about z within ±β (0: fixed).",
    "PoseBallSpec.position": "m: the ball's centre p0.",
    "PoseBallSpec.rpy_deg": "degrees: nominal orientation R0, URDF rpy (fixed x, y, z).",
    "PoseBallSpec.radius": "m: ρ, the ball of positions.",
    "PoseBallSpec.axis_tolerance_deg": "degrees: α, the approach axis within α of R0's z.",
    "PoseBallSpec.roll_tolerance_deg": "degrees: β, roll within ±β (≥ 180: free).",
    "FixedPoseSpec.position": "m: the one admitted position.",
    "FixedPoseSpec.rpy_deg": "degrees: the one admitted orientation, URDF rpy.",
    "TrapezoidalSpec.duration": "s: T.",
    "TrapezoidalSpec.accel_fraction": "Acceleration (and deceleration) phase, fraction of T.",
    "TrapezoidalSpec.nodes": "Uniform samples of the ideal profile the spline passes through.",
    "NodesSpec.duration": "s: T.",
    "NodesSpec.values": "s at uniform times, both ends included (0 first, 1 last).",
    "MinimumJerkSpec.duration": "s: T.",
    "SCurveSpec.duration": "s: T (at least the limits' shortest profile).",
    "MotionLawSearchSpec.nodes": "Nodes of the optimised law, ends included.",
    "MotionLawSearchSpec.iterations": "Case B: sweeps of the law's pattern search at most.",
    "MinimaxSettings.trust_region_max": "Largest half-width of the trust region.",
    "OptimizerSpec.time_budget_s": "s: wall-time budget of the whole run.",
    "OptimizerSpec.motion_law": "Optimise the law's nodes: case B (first) or C (jointly).",
    "OptimizerSpec.minimax": "Settings of the minimax method.",
    "OptimizerSpec.global_search": "Settings of the global method.",
    "SweepSpec.key": "The dotted key swept (motion_law.trapezoidal.duration, ...).",
    "BoxSpec.name": "Unique obstacle name (clearance pairs name it).",
    "BoxSpec.position": "m: the box's centre, world frame.",
    "BoxSpec.rpy_deg": "degrees: orientation, URDF rpy (fixed x, y, z).",
    "BoxSpec.size": "m: edge lengths along the box's x, y, z.",
    "CylinderSpec.name": "Unique obstacle name.",
    "CylinderSpec.position": "m: the cylinder's centre, world frame.",
    "CylinderSpec.rpy_deg": "degrees: orientation; the axis is the pose's z.",
    "CylinderSpec.radius": "m.",
    "CylinderSpec.length": "m, along the axis.",
    "SphereSpec.name": "Unique obstacle name.",
    "SphereSpec.position": "m: the centre, world frame.",
    "SphereSpec.radius": "m.",
}
