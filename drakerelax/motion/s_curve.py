"""The ``s_curve`` motion law: a jerk-limited profile of the tool-point arc length (ruckig).

The user limits the tool point's speed, acceleration and jerk along the path (m/s, m/s²,
m/s³). ruckig computes the rest-to-rest profile over the path length L with those
limits and with ``minimum_duration = T``, i.e. stretched to exactly the law's duration
T; the law is that profile divided by L, s(t) = p(t) / L. Its jerk is piecewise
constant (seven phases), so s, ṡ, s̈ are continuous and the joint jerk is bounded.
A T shorter than the time-optimal profile cannot be reached: that is an error that
states the shortest possible T.

The path length. A law is s(t) on the *normalised* arc length, but the limits are in
metres, so the law needs L. Before the first trajectory is built L is unknown, so the
scenario builds the law *unbound* (``path_length=None``); the evaluator binds it, once,
to the tool-path length of the first path it evaluates -- the nominal (initial) path --
with :meth:`SCurve.for_path_length`, and the optimiser keeps that law for every
candidate path. On a relaxed path of length L' the tool-point speed, acceleration and
jerk are the nominal ones times L'/L (within ±2 % on the C-arm arc with ±0.02 m cones):
the process fixes s(t), as with the other laws.
"""

import math
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Trajectory

from drakerelax.errors import MotionLawError, positive
from drakerelax.motion.base import MotionLaw, check_duration

_WHERE = "motion_law.s_curve"


def _positive(value, key):
    return positive(value, f"{_WHERE}.{key}", MotionLawError)


@dataclass
class SCurveSpec:
    """``motion_law.s_curve``: jerk-limited law (ruckig) with tool-point limits, stretched
    to ``duration``."""

    duration: float = 0.0
    max_speed: float = 0.0  #: m/s along the tool path
    max_acceleration: float = 0.0  #: m/s²
    max_jerk: float = 0.0  #: m/s³


def rest_to_rest_profile(distance, max_speed, max_acceleration, max_jerk, duration=None):
    """A one-DoF rest-to-rest ruckig profile over ``distance``.

    Returns
    -------
    boundaries : ndarray, shape (8,)
        Start times of the seven constant-jerk phases and the end time.
    p, v, a : ndarray, shape (8,)
        Position, velocity and acceleration at those times.
    jerk : ndarray, shape (7,)
    """
    otg = Ruckig(1)
    inp = InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [distance], [0.0], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = (
        [max_speed],
        [max_acceleration],
        [max_jerk],
    )
    if duration is not None:
        inp.minimum_duration = duration
    trajectory = Trajectory(1)
    result = otg.calculate(inp, trajectory)
    if result not in (Result.Working, Result.Finished):
        raise MotionLawError(f"{_WHERE}: ruckig cannot compute the profile ({result})")
    profile = trajectory.profiles[0][0]
    boundaries = np.concatenate([[0.0], np.cumsum(profile.t)])
    return (
        boundaries,
        np.array(profile.p),
        np.array(profile.v),
        np.array(profile.a),
        np.array(profile.j),
    )


def shortest_duration(path_length, max_speed, max_acceleration, max_jerk):
    """The duration of the time-optimal jerk-limited profile over ``path_length``."""
    return float(rest_to_rest_profile(path_length, max_speed, max_acceleration, max_jerk)[0][-1])


class SCurve(MotionLaw):
    """Jerk-limited law with tool-point limits, stretched to the duration T (ruckig).

    Parameters
    ----------
    duration : float
        T in s.
    max_speed, max_acceleration, max_jerk : float
        Tool-point limits along the path, m/s, m/s², m/s³.
    path_length : float, optional
        Tool-path length L in m. Without it the law is *unbound*: it has a duration but
        cannot be evaluated until :meth:`for_path_length` gives it L.

    Raises
    ------
    MotionLawError
        When T is shorter than the shortest possible duration under the limits (the
        message states that duration).
    """

    kind = "s_curve"
    Spec = SCurveSpec

    def __init__(self, duration, max_speed, max_acceleration, max_jerk, path_length=None):
        self.duration = check_duration(duration, _WHERE)
        self.max_speed = _positive(max_speed, "max_speed")
        self.max_acceleration = _positive(max_acceleration, "max_acceleration")
        self.max_jerk = _positive(max_jerk, "max_jerk")
        self.path_length = None if path_length is None else _positive(path_length, "path_length")
        self.min_duration = None
        if self.path_length is not None:
            self._bind()

    @property
    def breaks(self):
        return np.zeros(0) if self.path_length is None else self._times[1:-1]

    @property
    def needs_path_length(self):
        return self.path_length is None

    def for_path_length(self, path_length):
        """This law bound to a tool path of ``path_length`` m."""
        return SCurve(
            self.duration, self.max_speed, self.max_acceleration, self.max_jerk, path_length
        )

    def _bind(self):
        L = self.path_length
        self.min_duration = shortest_duration(
            L, self.max_speed, self.max_acceleration, self.max_jerk
        )
        if self.duration < self.min_duration * (1.0 - 1e-12):
            shortest = math.ceil(self.min_duration * 1e4) / 1e4
            raise MotionLawError(
                f"{_WHERE}.duration: {self.duration:g} s is too short: the tool path is "
                f"{L:.4g} m long, and with max_speed {self.max_speed:g} m/s, max_acceleration "
                f"{self.max_acceleration:g} m/s², max_jerk {self.max_jerk:g} m/s³ the shortest "
                f"possible duration is {shortest:.4f} s"
            )
        times, p, v, a, j = rest_to_rest_profile(
            L, self.max_speed, self.max_acceleration, self.max_jerk, self.duration
        )
        # ruckig meets T to round-off; the law's phases are scaled onto [0, T] exactly.
        self._times = times * (self.duration / times[-1])
        self._p, self._v, self._a, self._j = p / L, v / L, a / L, j / L
        self.check(_WHERE)

    def check(self, where=_WHERE):
        """An unbound law is checked when it is bound (the profile needs L)."""
        if self.path_length is not None:
            super().check(where)

    def _evaluate(self, t):
        if self.path_length is None:
            raise MotionLawError(
                f"{_WHERE}: the law needs the tool-path length; bind it with for_path_length(L)"
            )
        k = np.clip(np.searchsorted(self._times, t, side="right") - 1, 0, self._j.size - 1)
        d = t - self._times[k]
        j = self._j[k]
        a = self._a[k] + j * d
        v = self._v[k] + (self._a[k] + 0.5 * j * d) * d
        s = self._p[k] + (self._v[k] + (0.5 * self._a[k] + j * d / 6.0) * d) * d
        at_end = t >= self.duration
        s = np.where(at_end, 1.0, np.minimum(s, 1.0))
        v = np.where(at_end, 0.0, v)
        a = np.where(at_end, 0.0, a)
        return np.vstack([s, v, a, j])

    def describe(self):
        return (
            f"s_curve (≤ {self.max_speed:g} m/s, {self.max_acceleration:g} m/s², "
            f"{self.max_jerk:g} m/s³)"
        )
