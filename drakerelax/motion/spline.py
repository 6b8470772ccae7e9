"""The spline laws (paper §4.1): a C² cubic spline through uniform samples, with zero
slope at both ends (clamped), so its jerk is piecewise constant. ``trapezoidal`` samples
the ideal trapezoidal-velocity profile; ``nodes`` takes the values themselves (what the
case-B search moves).
"""

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from drakerelax.errors import MotionLawError
from drakerelax.limits import MAX_LAW_NODES
from drakerelax.motion.base import MotionLaw, check_duration


@dataclass
class TrapezoidalSpec:
    """``motion_law.trapezoidal``: duration (s), acceleration phase as a fraction of T,
    number of spline nodes."""

    duration: float = 0.0
    accel_fraction: float = 0.2
    nodes: int = 11


@dataclass
class NodesSpec:
    """``motion_law.nodes``: duration (s) and the s values at uniform times, ends included."""

    duration: float = 0.0
    values: list[float] = field(default_factory=list)


class SplineLaw(MotionLaw):
    """C² cubic spline through s values at uniform times, clamped at rest at both ends."""

    def __init__(self, duration, values, where="motion_law"):
        self.duration = check_duration(duration, where)
        values = np.asarray(values, float).reshape(-1)
        if values.size < 3:
            raise MotionLawError(f"{where}: needs at least 3 node values, got {values.size}")
        if values.size > MAX_LAW_NODES:
            raise MotionLawError(
                f"{where}: {values.size:,} node values; at most {MAX_LAW_NODES:,} are allowed"
            )
        if not np.all(np.isfinite(values)):
            raise MotionLawError(f"{where}: node values must be finite")
        self.values = values
        self.times = np.linspace(0.0, self.duration, values.size)
        self._spline = CubicSpline(self.times, values, bc_type=((1, 0.0), (1, 0.0)))
        self._derivatives = [self._spline.derivative(k) for k in (1, 2, 3)]
        self.check(where)

    @property
    def breaks(self):
        return self.times[1:-1]

    def _evaluate(self, t):
        return np.vstack([self._spline(t)] + [d(t) for d in self._derivatives])

    def _slowest(self):
        # ṡ is piecewise quadratic: its minimum is at a knot or where s̈ = 0.
        candidates = np.concatenate([self.times, self._derivatives[1].roots(extrapolate=False)])
        candidates = candidates[np.isfinite(candidates)]
        speed = self._derivatives[0](candidates)
        k = int(np.argmin(speed))
        return candidates[k], speed[k]


class Nodes(SplineLaw):
    """The law given by its node values s_k at uniform times (what case B optimises).

    ``values`` includes both ends: ``values[0] == 0`` and ``values[-1] == 1``.
    """

    kind = "nodes"
    Spec = NodesSpec

    def __init__(self, duration, values):
        super().__init__(duration, values, where="motion_law.nodes")

    def describe(self):
        return f"nodes ({self.values.size} nodes)"


def trapezoidal_profile(t, duration, accel_fraction):
    """The ideal trapezoidal-velocity law s(t): constant acceleration for
    ``accel_fraction`` of T, cruise, constant deceleration for the same time."""
    t = np.asarray(t, float)
    t_a = accel_fraction * duration
    v = 1.0 / (duration - t_a)
    a = v / t_a
    rising = 0.5 * a * t**2
    cruising = 0.5 * a * t_a**2 + v * (t - t_a)
    falling = 1.0 - 0.5 * a * (duration - t) ** 2
    return np.where(t < t_a, rising, np.where(t <= duration - t_a, cruising, falling))


class Trapezoidal(SplineLaw):
    """The paper's case-A law: a cubic spline through ``nodes`` uniform samples of the
    ideal trapezoidal-velocity profile."""

    kind = "trapezoidal"
    Spec = TrapezoidalSpec

    def __init__(self, duration, accel_fraction=0.2, nodes=11):
        where = "motion_law.trapezoidal"
        duration = check_duration(duration, where)
        if not 0.0 < accel_fraction <= 0.5:
            raise MotionLawError(
                f"{where}.accel_fraction: must be in (0, 0.5], got {accel_fraction}"
            )
        if int(nodes) != nodes or not 3 <= nodes <= MAX_LAW_NODES:
            raise MotionLawError(
                f"{where}.nodes: must be an integer from 3 to {MAX_LAW_NODES:,}, got {nodes}"
            )
        self.accel_fraction = float(accel_fraction)
        times = np.linspace(0.0, duration, int(nodes))
        super().__init__(
            duration, trapezoidal_profile(times, duration, accel_fraction), where=where
        )

    def describe(self):
        return f"trapezoidal ({100 * self.accel_fraction:g} % accel, {self.values.size} nodes)"


def nodes_from(law, count):
    """A ``nodes`` law sampling ``law`` at ``count`` uniform times (case B's start)."""
    times = np.linspace(0.0, law.duration, count)
    values = law.evaluate(times)[0]
    values[0], values[-1] = 0.0, 1.0
    return Nodes(law.duration, values)
