"""Scenarios: the YAML schema, its checks, the path shorthands, and the built problem."""

from drakerelax.scenario.build import (
    Scenario,
    build_motion_law,
    build_robot,
    build_volumes,
    bundled_scenario,
    load_scenario,
    scenario_from_yaml,
    scenario_path,
)
from drakerelax.scenario.schema import (
    SHORTHANDS,
    ConeArcSpec,
    GlobalSettings,
    MinimaxSettings,
    MotionLawSearchSpec,
    MotionLawSpec,
    OptimizerSpec,
    PathEntry,
    RobotSpec,
    ScenarioSpec,
)
from drakerelax.scenario.shorthands import cone_arc_volumes, expand
from drakerelax.scenario.yaml_checks import dump_spec, load_spec, parse_spec

__all__ = [
    "SHORTHANDS",
    "ConeArcSpec",
    "GlobalSettings",
    "MinimaxSettings",
    "MotionLawSearchSpec",
    "MotionLawSpec",
    "OptimizerSpec",
    "PathEntry",
    "RobotSpec",
    "Scenario",
    "ScenarioSpec",
    "build_motion_law",
    "build_robot",
    "build_volumes",
    "bundled_scenario",
    "cone_arc_volumes",
    "dump_spec",
    "expand",
    "load_scenario",
    "load_spec",
    "parse_spec",
    "scenario_from_yaml",
    "scenario_path",
]
