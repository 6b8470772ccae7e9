"""drakerelax: robot trajectory optimisation for the relaxed end-effector path.

Implements Alatartsev et al., *Robot Trajectory Optimization for the Relaxed
End-effector Path* (ICINCO 2014) on Drake::

    import drakerelax as dr
    scenario = dr.load_scenario("scenario.yaml")
    result = dr.optimize(scenario, iterations=10)
    result.save("out/")
"""

from drakerelax.costs import COSTS, max_joint_acceleration, max_joint_jerk, rms_joint_jerk
from drakerelax.errors import (DrakeRelaxError, IKError, ModelError, MotionLawError,
                               ScenarioError)
from drakerelax.evaluate import Evaluation, Evaluator
from drakerelax.feasibility import Feasibility, Violation, check_limits
from drakerelax.ik import solve_via_point
from drakerelax.motion_laws import MinimumJerk, MotionLaw, Nodes, Trapezoidal
from drakerelax.s_curve import SCurve
from drakerelax.envelope import speed_envelope, trajectory_envelope
from drakerelax.approach import JointMove, robot_program
from drakerelax.optimize import optimize, optimize_motion_law
from drakerelax.report import write_report
from drakerelax.results import Result, ViaPoint
from drakerelax.robot import Robot
from drakerelax.scenario import (Scenario, ScenarioSpec, bundled_scenario, expand,
                                 load_scenario, scenario_from_yaml)
from drakerelax.trajectory import JointTrajectory, Resolution, Samples, build_trajectory
from drakerelax.volumes import FixedPose, PoseBall, TruncatedCone, ViaVolume

__version__ = "0.1.0"

__all__ = [
    "COSTS", "DrakeRelaxError", "Evaluation", "Evaluator", "Feasibility", "FixedPose",
    "IKError", "JointTrajectory", "MinimumJerk", "ModelError", "MotionLaw",
    "MotionLawError", "Nodes", "PoseBall", "Resolution", "Result", "Robot", "Samples",
    "Scenario", "ScenarioError", "ScenarioSpec", "Trapezoidal", "TruncatedCone",
    "ViaPoint", "ViaVolume", "Violation", "build_trajectory", "bundled_scenario",
    "check_limits", "expand", "load_scenario", "max_joint_acceleration", "max_joint_jerk",
    "optimize", "optimize_motion_law", "rms_joint_jerk", "scenario_from_yaml",
    "solve_via_point", "write_report",
    "SCurve", "speed_envelope", "trajectory_envelope", "JointMove", "robot_program",
]
