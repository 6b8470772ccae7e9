"""From via configurations to a timed joint trajectory: the paper's GetTraj builder,
:class:`JointTrajectory` with analytic derivatives, and the approach/retract program."""

from drakerelax.trajectory.builder import (
    JointTrajectory,
    Resolution,
    Samples,
    build_trajectory,
    sample_times,
)
from drakerelax.trajectory.program import JointMove, Program, robot_program

__all__ = [
    "JointMove",
    "JointTrajectory",
    "Program",
    "Resolution",
    "Samples",
    "build_trajectory",
    "robot_program",
    "sample_times",
]
