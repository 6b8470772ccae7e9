"""The speed envelope of a joint path: time-optimal path parameterisation (toppra).

For a joint path Q̃(σ), σ ∈ [0, 1] (the re-splined path of a :class:`JointTrajectory`),
and per-joint velocity and acceleration limits, TOPP-RA (Pham & Pham 2018) gives the
largest path velocity ṡ*(σ) with which the path can be traversed from rest to rest:
every rest-to-rest parameterisation that keeps the limits lies below it, and following
it is the fastest traversal, ``min_duration_s``.

A fixed motion law s(t) traverses the path with ṡ at each path position σ = s(t). It is
inside the admissible region of the phase plane when, along the path,

* its state is below the envelope: ṡ ≤ ṡ*(σ) (the controllable and reachable set), and
* its control is admissible there: |Q̃'(σ) s̈ + Q̃''(σ) ṡ²| ≤ q̈_max and |Q̃'(σ) ṡ| ≤ q̇_max,
  the constraint rows toppra itself uses.

``margin`` is the tightest of these ratios, each written as a speed factor (ṡ/ṡ*,
|q̇|/q̇_max, √(|q̈|/q̈_max)): playing the law's shape k times faster multiplies every one
of them by k, so 1.0 means the law touches the limit, 0.8 means it could be played
1/0.8 = 1.25 times faster, and the law's shape cannot be played in less than
T · margin (≥ ``min_duration_s``). The first item alone cannot see a law that
accelerates too hard at low speed (its state is below ṡ* while its control is not
admissible); the second alone is the grid check, on toppra's σ grid instead of the time
grid. Together they are the admissible region, so a uniformly time-scaled law is
outside it exactly when the grid check fails (tests/test_envelope.py checks both ways).
``LawMargin.speed_ratio`` keeps ṡ/ṡ* along the path for plots.

Which toppra: the ``toppra`` package (seidel solver wrapper). Both it and Drake's
``pydrake.multibody.optimization.Toppra`` were measured on the case-A paths (initial,
and after one iteration) with the same uniform grids, each time-optimal law sampled at
1 kHz and judged by the grid check (``benchmarks/compare_toppra.py``). At 1000 grid
intervals the package takes 17-18 ms per call and its law uses the limits to 1.0005 /
1.0004 (velocity / acceleration, initial path) and 1.0002 / 1.0018 (after one
iteration) of their value. Drake's Toppra with the interpolation discretisation computes
the same numbers where it succeeds, but takes 90-200 ms per call (5x), and on the
initial path it fails outright at 1000 intervals ("failed to find the maximum path
acceleration"); with the collocation discretisation it overshoots the acceleration
limits by 13-15 % at 1000 intervals. Drake also needs the path as a
``PiecewisePolynomial`` and a plant, and exposes neither ṡ* nor the controllable sets.
So the package is kept, on a uniform grid of ``DEFAULT_GRID`` intervals in σ (uniform
in tool-point distance).

This module is layer 2: it knows paths, motion laws and limits, not scenarios.
"""

import importlib
import logging
import sys
import types
from dataclasses import dataclass

import numpy as np

from drakerelax.errors import DrakeRelaxError


class _OnFirstUse(types.ModuleType):
    """Stands in for a module until an attribute of it is asked for, then imports it."""

    def __getattr__(self, name):
        if sys.modules.get(self.__name__) is self:  # still standing in: not there yet
            raise AttributeError(name)
        return getattr(importlib.import_module(self.__name__), name)


def _import_toppra():
    """toppra, without matplotlib.pyplot: ``toppra.algorithm.algorithm`` imports pyplot at
    module level for a plotting helper, and that was 1.4 s of a 5.8 s ``optimize`` run
    (python -X importtime). While toppra is imported, matplotlib and pyplot are stand-ins
    that import the real modules on first use (toppra's ``plt`` stays one)."""
    stand_ins = {}
    if "matplotlib.pyplot" not in sys.modules:
        for name in ("matplotlib", "matplotlib.pyplot"):
            if name not in sys.modules:
                stand_ins[name] = sys.modules[name] = _OnFirstUse(name)
    try:
        import toppra.algorithm
        import toppra.constraint
    finally:
        for name, module in stand_ins.items():
            if sys.modules.get(name) is module:
                del sys.modules[name]
    return toppra


toppra = _import_toppra()

#: Grid intervals in σ: the time-optimal law then uses its limits to within 0.1 %.
DEFAULT_GRID = 1000

#: A limit this large stands in for "none" (toppra needs finite bounds).
_NO_LIMIT = 1e12

logging.getLogger("toppra").setLevel(logging.ERROR)  # its warnings become our errors


class _ToppraPath(toppra.interpolator.AbstractGeometricPath):
    """A path given as ``path(sigma, order)`` on σ ∈ [0, 1], in toppra's interface."""

    def __init__(self, path, dof):
        self._path = path
        self._dof = int(dof)

    def __call__(self, path_positions, order=0):
        return np.asarray(self._path(np.asarray(path_positions, float), order), float)

    @property
    def dof(self):
        return self._dof

    @property
    def path_interval(self):
        return np.array([0.0, 1.0])


@dataclass
class LawMargin:
    """How close a motion law comes to the speed envelope.

    Attributes
    ----------
    margin : float
        Tightest ratio along the path as a speed factor; 1.0 touches the limit.
    sigma : float
        Normalised arc length where it occurs.
    time_s : float
        Time of the law at which it occurs.
    limit : str
        What binds there: ``"velocity of <joint>"``, ``"acceleration of <joint>"``,
        or ``"time-optimal envelope (<the most active of those>)"`` when ṡ/ṡ* is the
        tightest ratio.
    speed_ratio : ndarray, shape (N+1,)
        ṡ_law / ṡ* at each grid point (0 at the ends, where both are at rest).
    """

    margin: float
    sigma: float
    time_s: float
    limit: str
    speed_ratio: np.ndarray

    @property
    def ok(self):
        return self.margin <= 1.0

    def as_dict(self):
        return {
            "margin": float(self.margin),
            "sigma": float(self.sigma),
            "time_s": float(self.time_s),
            "limit": self.limit,
        }


@dataclass
class SpeedEnvelope:
    """The time-optimal parameterisation of a joint path under velocity and
    acceleration limits.

    Attributes
    ----------
    gridpoints : ndarray, shape (N+1,)
        σ_i of the toppra grid.
    sd_max : ndarray, shape (N+1,)
        ṡ*(σ_i), the maximal admissible path velocity (1/s); 0 at both ends.
    times : ndarray, shape (N+1,)
        Time at which the time-optimal law reaches σ_i.
    min_duration_s : float
        The shortest rest-to-rest traversal of the path.
    """

    gridpoints: np.ndarray
    sd_max: np.ndarray
    times: np.ndarray
    min_duration_s: float
    path: object
    velocity_limits: np.ndarray
    acceleration_limits: np.ndarray
    joint_names: list

    def time_optimal(self, t):
        """σ, ṡ, s̈ of the time-optimal law at times ``t`` (constant s̈ between grid
        points, as toppra computes it): three arrays of shape (N,)."""
        t = np.clip(np.atleast_1d(np.asarray(t, float)), 0.0, self.min_duration_s)
        step = np.diff(self.gridpoints)
        u = (self.sd_max[1:] ** 2 - self.sd_max[:-1] ** 2) / (2.0 * step)
        i = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, step.size - 1)
        tau = t - self.times[i]
        sd = self.sd_max[i] + u[i] * tau
        sigma = self.gridpoints[i] + self.sd_max[i] * tau + 0.5 * u[i] * tau**2
        return np.clip(sigma, 0.0, 1.0), np.maximum(sd, 0.0), u[i]

    def margin_of(self, motion_law):
        """How close ``motion_law`` (s(t) on this path) comes to the envelope.

        Returns
        -------
        LawMargin
        """
        sigma = self.gridpoints
        t = motion_law.time_at(sigma)
        t[0], t[-1] = 0.0, motion_law.duration
        _, sd, sdd, _ = motion_law.evaluate(t)
        Q1, Q2 = self.path(sigma, 1), self.path(sigma, 2)
        speed = np.zeros_like(sigma)
        inner = self.sd_max > 0
        speed[inner] = sd[inner] / self.sd_max[inner]
        velocity = np.abs(Q1 * sd[:, None]) / self.velocity_limits
        acceleration = np.abs(Q2 * sd[:, None] ** 2 + Q1 * sdd[:, None])
        acceleration = np.sqrt(acceleration / self.acceleration_limits)
        local = np.hstack([velocity, acceleration])
        labels = [f"velocity of {j}" for j in self.joint_names] + [
            f"acceleration of {j}" for j in self.joint_names
        ]
        k_speed = int(np.argmax(speed))
        k, j = np.unravel_index(int(np.argmax(local)), local.shape)
        if speed[k_speed] > local[k, j]:
            # Name the joint limit that is the most active where the law meets ṡ*.
            k = k_speed
            j = int(np.argmax(local[k]))
            value, label = float(speed[k]), f"time-optimal envelope ({labels[j]})"
        else:
            value, label = float(local[k, j]), labels[j]
        return LawMargin(value, float(sigma[k]), float(t[k]), label, speed)


def speed_envelope(
    path, velocity_limits, acceleration_limits, joint_names=None, gridpoints=DEFAULT_GRID
):
    """Time-optimal path parameterisation of ``path`` under joint limits (toppra).

    Parameters
    ----------
    path : callable
        ``path(sigma, order)`` → ndarray, shape (N, nq): the joint path Q̃ and its
        derivatives on σ ∈ [0, 1] (e.g. ``JointTrajectory.path``).
    velocity_limits, acceleration_limits : array-like, shape (nq,)
        Symmetric bounds; infinite entries are no limit.
    joint_names : list of str, optional
    gridpoints : int or array-like
        Number of uniform grid intervals in σ, or the grid itself (from 0 to 1).

    Returns
    -------
    SpeedEnvelope

    Raises
    ------
    DrakeRelaxError
        When toppra cannot parameterise the path.
    """
    velocity_limits = np.asarray(velocity_limits, float).reshape(-1)
    acceleration_limits = np.asarray(acceleration_limits, float).reshape(-1)
    nq = velocity_limits.size
    if joint_names is None:
        joint_names = [f"joint {j}" for j in range(nq)]
    grid = (
        np.linspace(0.0, 1.0, int(gridpoints) + 1)
        if np.ndim(gridpoints) == 0
        else np.asarray(gridpoints, float)
    )
    v = np.where(np.isfinite(velocity_limits), velocity_limits, _NO_LIMIT)
    a = np.where(np.isfinite(acceleration_limits), acceleration_limits, _NO_LIMIT)
    instance = toppra.algorithm.TOPPRA(
        [
            toppra.constraint.JointVelocityConstraint(np.column_stack([-v, v])),
            toppra.constraint.JointAccelerationConstraint(np.column_stack([-a, a])),
        ],
        _ToppraPath(path, nq),
        gridpoints=grid,
        solver_wrapper="seidel",
    )
    _, sd, _ = instance.compute_parameterization(0.0, 0.0)
    if sd is None or not np.all(np.isfinite(sd)):
        raise DrakeRelaxError(
            "speed envelope: toppra cannot parameterise the path "
            f"({instance.problem_data.return_code})"
        )
    sd = np.maximum(np.asarray(sd, float), 0.0)
    sd[0] = sd[-1] = 0.0
    steps = 2.0 * np.diff(grid) / (sd[:-1] + sd[1:])
    times = np.concatenate([[0.0], np.cumsum(steps)])
    return SpeedEnvelope(grid, sd, times, float(times[-1]), path, v, a, list(joint_names))


@dataclass
class Envelope:
    """The speed envelope of a trajectory's path and its motion law's margin in it."""

    envelope: SpeedEnvelope
    law: LawMargin

    @property
    def min_duration_s(self):
        return self.envelope.min_duration_s

    @property
    def margin(self):
        return self.law.margin

    def as_dict(self):
        return {"min_duration_s": float(self.min_duration_s), **self.law.as_dict()}


def trajectory_envelope(trajectory, velocity_limits, acceleration_limits, gridpoints=DEFAULT_GRID):
    """The speed envelope of a :class:`JointTrajectory`'s path and the margin of its own
    motion law in it; None when no joint has a finite limit."""
    velocity_limits = np.asarray(velocity_limits, float)
    acceleration_limits = np.asarray(acceleration_limits, float)
    if not (np.any(np.isfinite(velocity_limits)) or np.any(np.isfinite(acceleration_limits))):
        return None
    envelope = speed_envelope(
        trajectory.path, velocity_limits, acceleration_limits, trajectory.joint_names, gridpoints
    )
    return Envelope(envelope, envelope.margin_of(trajectory.motion_law))
