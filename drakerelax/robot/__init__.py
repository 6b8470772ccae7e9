"""The robot model: plant and scene graph, frames, limits, batched forward kinematics."""

from drakerelax.robot.resources import PACKAGE_NAME, add_model, models_dir, resolve_model
from drakerelax.robot.robot import Robot

__all__ = ["PACKAGE_NAME", "Robot", "add_model", "models_dir", "resolve_model"]
