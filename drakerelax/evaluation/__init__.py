"""The evaluation of a candidate path: volume parameters (and law nodes) → via-point IK →
trajectory → cost and limits (:mod:`~drakerelax.evaluation.evaluator`), and the cost
registry it reads (:mod:`~drakerelax.evaluation.costs`)."""

from drakerelax.evaluation.costs import (
    COSTS,
    max_joint_acceleration,
    max_joint_jerk,
    rms_joint_jerk,
)
from drakerelax.evaluation.evaluator import Evaluation, Evaluator

__all__ = [
    "COSTS",
    "Evaluation",
    "Evaluator",
    "max_joint_acceleration",
    "max_joint_jerk",
    "rms_joint_jerk",
]
