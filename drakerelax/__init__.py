"""drakerelax: robot trajectory optimisation for the relaxed end-effector path.

Implements Alatartsev et al., *Robot Trajectory Optimization for the Relaxed
End-effector Path* (ICINCO 2014) on Drake, then goes beyond it::

    import drakerelax as dr
    scenario = dr.load_scenario("scenario.yaml")
    result = dr.optimize(scenario)
    result.save("out/")
"""

import importlib
import sys

from drakerelax import _startup  # first: Ctrl-C during the imports exits quietly
from drakerelax.batch import batch  # dr.batch (the module stays importable by name)
from drakerelax.check import (
    Envelope,
    Feasibility,
    Violation,
    check_limits,
    speed_envelope,
    trajectory_envelope,
)
from drakerelax.costs import COSTS, max_joint_acceleration, max_joint_jerk, rms_joint_jerk
from drakerelax.errors import (
    DrakeRelaxError,
    IKError,
    ModelError,
    MotionLawError,
    ScenarioError,
    StopReason,
)
from drakerelax.evaluator import Evaluation, Evaluator
from drakerelax.ik import solve_via_point
from drakerelax.motion import MinimumJerk, MotionLaw, Nodes, SCurve, Trapezoidal
from drakerelax.report import write_report
from drakerelax.results import Result, ViaPoint
from drakerelax.robot import Robot
from drakerelax.scenario import (
    Scenario,
    ScenarioSpec,
    bundled_scenario,
    expand,
    load_scenario,
    scenario_from_yaml,
)
from drakerelax.search import METHODS, optimize, optimize_motion_law
from drakerelax.search.placement import PlacementResult, place
from drakerelax.trajectory import (
    JointMove,
    JointTrajectory,
    Program,
    Resolution,
    Samples,
    build_trajectory,
    robot_program,
)
from drakerelax.volumes import FixedPose, PoseBall, TruncatedCone, ViaVolume

__version__ = "0.1.0"

#: Module paths of earlier releases, kept importable (``import drakerelax.envelope``).
_MOVED = {
    "drakerelax.approach": "drakerelax.trajectory.program",
    "drakerelax.envelope": "drakerelax.check.envelope",
    "drakerelax.evaluate": "drakerelax.evaluator",
    "drakerelax.feasibility": "drakerelax.check.limits",
    "drakerelax.motion_laws": "drakerelax.motion.spline",
    "drakerelax.s_curve": "drakerelax.motion.s_curve",
}
for _old, _new in _MOVED.items():
    sys.modules.setdefault(_old, importlib.import_module(_new))

__all__ = [
    "COSTS",
    "DrakeRelaxError",
    "Envelope",
    "Evaluation",
    "Evaluator",
    "Feasibility",
    "FixedPose",
    "IKError",
    "JointMove",
    "JointTrajectory",
    "METHODS",
    "MinimumJerk",
    "ModelError",
    "MotionLaw",
    "MotionLawError",
    "Nodes",
    "PlacementResult",
    "PoseBall",
    "Program",
    "Resolution",
    "Result",
    "Robot",
    "SCurve",
    "Samples",
    "Scenario",
    "ScenarioError",
    "ScenarioSpec",
    "StopReason",
    "Trapezoidal",
    "TruncatedCone",
    "ViaPoint",
    "ViaVolume",
    "Violation",
    "batch",
    "build_trajectory",
    "bundled_scenario",
    "check_limits",
    "expand",
    "load_scenario",
    "max_joint_acceleration",
    "max_joint_jerk",
    "optimize",
    "optimize_motion_law",
    "place",
    "rms_joint_jerk",
    "robot_program",
    "scenario_from_yaml",
    "solve_via_point",
    "speed_envelope",
    "trajectory_envelope",
    "write_report",
]

_startup.imports_done()
