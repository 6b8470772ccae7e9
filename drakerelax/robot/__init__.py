"""The robot model: plant and scene graph, frames, limits, batched forward kinematics."""

from drakerelax.robot.analytic_ik import OrthoParallelIK
from drakerelax.robot.resources import PACKAGE_NAME, add_model, models_dir, resolve_model
from drakerelax.robot.robot import IK_SOLVERS, Robot

__all__ = [
    "IK_SOLVERS",
    "PACKAGE_NAME",
    "OrthoParallelIK",
    "Robot",
    "add_model",
    "models_dir",
    "resolve_model",
]
