"""Trajectory costs: functions of the sampled trajectory (paper eq. 1 and friends).

A cost takes :class:`~drakerelax.trajectory.Samples` (the trajectory on the grid
t = k / sample_rate_hz) and returns a float; any such function plugs into the optimiser.
"""

import numpy as np


def max_joint_jerk(samples):
    """Paper eq. 1: max over joints and grid times of |d³q/dt³| (rad/s³)."""
    return float(np.max(np.abs(samples.qddd)))


def rms_joint_jerk(samples):
    """Root mean square of the joint jerk over joints and grid times (rad/s³)."""
    return float(np.sqrt(np.mean(samples.qddd**2)))


def max_joint_acceleration(samples):
    """Max over joints and grid times of |q̈| (rad/s²)."""
    return float(np.max(np.abs(samples.qdd)))


def _max_abs(values):
    """(K, N, nq) -> (K,): max |value| of each candidate."""
    return np.max(np.abs(values), axis=(1, 2))


#: The same costs on K stacked candidates at once, ``(q, qd, qdd, qddd)`` each
#: (K, N, nq) -> (K,); a cost not listed here is called candidate by candidate.
BATCHED = {
    max_joint_jerk: lambda q, qd, qdd, qddd: _max_abs(qddd),
    rms_joint_jerk: lambda q, qd, qdd, qddd: np.sqrt(np.mean(qddd**2, axis=(1, 2))),
    max_joint_acceleration: lambda q, qd, qdd, qddd: _max_abs(qdd),
}

#: Named costs and their units, as the scenario's ``cost`` key names them.
COSTS = {
    "max_joint_jerk": (max_joint_jerk, "rad/s^3"),
    "rms_joint_jerk": (rms_joint_jerk, "rad/s^3"),
    "max_joint_acceleration": (max_joint_acceleration, "rad/s^2"),
}
