"""Motion laws: the normalised tool-point arc length s(t) the process imposes (paper §2).

A motion law maps [0, T] onto [0, 1], is monotone, starts and ends at rest, and has a
bounded third derivative, so joint jerk is defined everywhere. ``evaluate(t)`` returns
s and its first three time derivatives for an array of times in one call.

The spline laws follow the paper (§4.1): a C² cubic spline through uniform samples, with
zero slope at both ends (clamped), so its jerk is piecewise constant.
"""

import numpy as np
from scipy.interpolate import CubicSpline

from drakerelax.errors import MotionLawError

#: How far below zero the speed ṡ may dip (1/s) before a law counts as not monotone.
_MONOTONE_TOL = 1e-12


class MotionLaw:
    """Base class. Subclasses set ``duration`` and implement ``_evaluate``."""

    kind = ""
    duration = 0.0

    def evaluate(self, t):
        """s, ṡ, s̈, s⃛ at times ``t``.

        Parameters
        ----------
        t : array-like, shape (N,)
            Times in s; outside [0, T] the law holds still at its end values.

        Returns
        -------
        ndarray, shape (4, N)
        """
        t = np.atleast_1d(np.asarray(t, float))
        out = self._evaluate(np.clip(t, 0.0, self.duration))
        outside = (t < 0.0) | (t > self.duration)
        if np.any(outside):
            out[1:, outside] = 0.0
        return out

    def _evaluate(self, t):
        raise NotImplementedError

    def time_at(self, s_values):
        """The first times at which the law reaches the given values of s (bisection)."""
        s_values = np.atleast_1d(np.asarray(s_values, float))
        low = np.zeros_like(s_values)
        high = np.full_like(s_values, self.duration)
        for _ in range(60):  # 2^-60 T: far below any sample period
            mid = 0.5 * (low + high)
            below = self.evaluate(mid)[0] < s_values
            low = np.where(below, mid, low)
            high = np.where(below, high, mid)
        return 0.5 * (low + high)

    def describe(self):
        return self.kind

    def check(self, where="motion_law"):
        """Raise MotionLawError unless the law is a valid motion law."""
        T = self.duration
        s0, sT = self.evaluate([0.0, T])[:2].T
        if abs(s0[0]) > 1e-12 or abs(sT[0] - 1.0) > 1e-12:
            raise MotionLawError(f"{where}: must go from s(0) = 0 to s(T) = 1, "
                                 f"got s(0) = {s0[0]:g}, s(T) = {sT[0]:g}")
        if abs(s0[1]) > 1e-9 or abs(sT[1]) > 1e-9:
            raise MotionLawError(f"{where}: must start and end at rest, "
                                 f"got ṡ(0) = {s0[1]:g}, ṡ(T) = {sT[1]:g} 1/s")
        t_min, speed_min = self._slowest()
        if speed_min < -_MONOTONE_TOL:
            raise MotionLawError(f"{where}: not monotone: s decreases near t = {t_min:.3f} s "
                                 f"(ṡ = {speed_min:.4g} 1/s)")

    def _slowest(self):
        t = np.linspace(0.0, self.duration, 4001)
        speed = self.evaluate(t)[1]
        k = int(np.argmin(speed))
        return t[k], speed[k]


def _check_duration(duration, where):
    if not (np.isfinite(duration) and duration > 0):
        raise MotionLawError(f"{where}.duration: must be positive, got {duration}")
    return float(duration)


class SplineLaw(MotionLaw):
    """C² cubic spline through s values at uniform times, clamped at rest at both ends."""

    def __init__(self, duration, values, where="motion_law"):
        self.duration = _check_duration(duration, where)
        values = np.asarray(values, float).reshape(-1)
        if values.size < 3:
            raise MotionLawError(f"{where}: needs at least 3 node values, got {values.size}")
        if not np.all(np.isfinite(values)):
            raise MotionLawError(f"{where}: node values must be finite")
        self.values = values
        self.times = np.linspace(0.0, self.duration, values.size)
        self._spline = CubicSpline(self.times, values, bc_type=((1, 0.0), (1, 0.0)))
        self._derivatives = [self._spline.derivative(k) for k in (1, 2, 3)]
        self.check(where)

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

    def __init__(self, duration, accel_fraction=0.2, nodes=11):
        where = "motion_law.trapezoidal"
        duration = _check_duration(duration, where)
        if not 0.0 < accel_fraction <= 0.5:
            raise MotionLawError(f"{where}.accel_fraction: must be in (0, 0.5], "
                                 f"got {accel_fraction}")
        if int(nodes) != nodes or nodes < 3:
            raise MotionLawError(f"{where}.nodes: must be an integer ≥ 3, got {nodes}")
        self.accel_fraction = float(accel_fraction)
        times = np.linspace(0.0, duration, int(nodes))
        super().__init__(duration, trapezoidal_profile(times, duration, accel_fraction),
                         where=where)

    def describe(self):
        return (f"trapezoidal ({100 * self.accel_fraction:g} % accel, "
                f"{self.values.size} nodes)")


class MinimumJerk(MotionLaw):
    """The quintic s = 10τ³ − 15τ⁴ + 6τ⁵, τ = t/T: at rest with zero acceleration at
    both ends."""

    kind = "minimum_jerk"

    def __init__(self, duration):
        self.duration = _check_duration(duration, "motion_law.minimum_jerk")

    def _evaluate(self, t):
        T = self.duration
        tau = t / T
        return np.vstack([
            tau**3 * (10 - 15 * tau + 6 * tau**2),
            30 * tau**2 * (1 - tau) ** 2 / T,
            60 * tau * (1 - 3 * tau + 2 * tau**2) / T**2,
            60 * (1 - 6 * tau + 6 * tau**2) / T**3,
        ])


#: The motion-law types of this module by their scenario key (the jerk-limited
#: ``s_curve`` law, built on ruckig, is in :mod:`drakerelax.s_curve`).
MOTION_LAW_TYPES = {cls.kind: cls for cls in (Trapezoidal, MinimumJerk, Nodes)}


def nodes_from(law, count):
    """A ``nodes`` law sampling ``law`` at ``count`` uniform times (case B's start)."""
    times = np.linspace(0.0, law.duration, count)
    values = law.evaluate(times)[0]
    values[0], values[-1] = 0.0, 1.0
    return Nodes(law.duration, values)
