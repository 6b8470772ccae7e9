"""The motion-law protocol: the normalised tool-point arc length s(t) the process imposes
(paper §2).

A motion law maps [0, T] onto [0, 1], is monotone, starts and ends at rest, and has a
bounded third derivative, so joint jerk is defined everywhere. ``evaluate(t)`` returns
s and its first three time derivatives for an array of times in one call. A law type is
one module of this package whose class names its scenario ``kind`` and its ``Spec`` (the
dataclass of its YAML entry), registered in :data:`drakerelax.motion.MOTION_LAW_TYPES`.
"""

import dataclasses

import numpy as np

from drakerelax.errors import MotionLawError, positive
from drakerelax.limits import MIN_DURATION_S

#: How far below zero the speed ṡ may dip (1/s) before a law counts as not monotone.
_MONOTONE_TOL = 1e-12


def check_duration(duration, where):
    """``duration`` as a float, if it is finite and at least :data:`MIN_DURATION_S`
    (``where.duration`` at fault): a law's derivatives scale as 1/T³, which a denormal
    T (5e-324) makes infinite or a division by zero."""
    duration = positive(duration, f"{where}.duration", MotionLawError)
    if duration < MIN_DURATION_S:
        raise MotionLawError(
            f"{where}.duration: {duration!r} s is too short (at least {MIN_DURATION_S:g} s)"
        )
    return duration


class MotionLaw:
    """Base class. Subclasses set ``duration`` and implement ``_evaluate``."""

    kind = ""
    Spec = None
    duration = 0.0

    @property
    def breaks(self):
        """Interior times where s⃛ may jump (a spline's nodes, a profile's phases): there
        the joint jerk has two values, one from each side."""
        return np.zeros(0)

    @classmethod
    def from_spec(cls, spec):
        """The law of a scenario entry: the spec's fields are the constructor's arguments."""
        return cls(**dataclasses.asdict(spec))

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
            raise MotionLawError(
                f"{where}: must go from s(0) = 0 to s(T) = 1, "
                f"got s(0) = {s0[0]:g}, s(T) = {sT[0]:g}"
            )
        if abs(s0[1]) > 1e-9 or abs(sT[1]) > 1e-9:
            raise MotionLawError(
                f"{where}: must start and end at rest, got ṡ(0) = {s0[1]:g}, ṡ(T) = {sT[1]:g} 1/s"
            )
        t_min, speed_min = self._slowest()
        if speed_min < -_MONOTONE_TOL:
            raise MotionLawError(
                f"{where}: not monotone: s decreases near t = {t_min:.3f} s "
                f"(ṡ = {speed_min:.4g} 1/s)"
            )

    def _slowest(self):
        t = np.linspace(0.0, self.duration, 4001)
        speed = self.evaluate(t)[1]
        k = int(np.argmin(speed))
        return t[k], speed[k]
