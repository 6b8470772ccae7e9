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


#: Costs that are the largest |value| of one derivative, by its order (0 q, 1 q̇, 2 q̈,
#: 3 q⃛): the evaluator reads them off the per-joint extrema the sampling computes.
LARGEST_OF = {max_joint_jerk: 3, max_joint_acceleration: 2}

#: Other costs on K stacked candidates at once, ``(q, qd, qdd, qddd)`` each
#: (K, N, nq) -> (K,); a cost in neither table is called candidate by candidate.
BATCHED = {
    rms_joint_jerk: lambda q, qd, qdd, qddd: np.sqrt(np.mean(qddd**2, axis=(1, 2))),
}

#: Named costs and their units, as the scenario's ``cost`` key names them.
COSTS = {
    "max_joint_jerk": (max_joint_jerk, "rad/s^3"),
    "rms_joint_jerk": (rms_joint_jerk, "rad/s^3"),
    "max_joint_acceleration": (max_joint_acceleration, "rad/s^2"),
}
