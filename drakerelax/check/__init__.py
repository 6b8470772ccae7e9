"""Feasibility checks of a trajectory: joint limits on the sample grid and the toppra
speed envelope of its path."""

from drakerelax.check.envelope import Envelope, speed_envelope, trajectory_envelope
from drakerelax.check.limits import Feasibility, Violation, check_limits

__all__ = [
    "Envelope",
    "Feasibility",
    "Violation",
    "check_limits",
    "speed_envelope",
    "trajectory_envelope",
]
