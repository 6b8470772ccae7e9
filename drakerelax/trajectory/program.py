"""Approach and retract: jerk-limited joint moves that make a trajectory a whole program.

The effective motion starts and ends at a via configuration at rest. A robot program
also has to get there from a rest (``home``) configuration and back. Both moves are
rest-to-rest, time-optimal under the joint velocity, acceleration and jerk limits
(ruckig) along the straight line in joint space (all joints follow one normalised
profile, so box-shaped position limits are kept), and last a whole number of sample
periods, so the program lies on one sample grid t = k / f.

The moves end exactly at rest at their target (q̇ = q̈ = 0). At a junction the joint
acceleration therefore jumps to that of the motion law's start, which is zero for the
``minimum_jerk`` and ``s_curve`` laws and not for the spline laws (``trapezoidal``,
``nodes``), which start with ṡ = 0 but s̈ ≠ 0.

This module is layer 2: it knows trajectories and limits, not scenarios.
"""

import math
from dataclasses import dataclass

import numpy as np

from drakerelax.errors import DrakeRelaxError
from drakerelax.motion.s_curve import rest_to_rest_profile, shortest_duration
from drakerelax.trajectory.builder import sample_times


class JointMove:
    """A rest-to-rest, jerk-limited joint move along the straight line in joint space.

    The move is q(t) = q_start + λ(t) (q_goal − q_start) with λ a time-optimal ruckig
    profile from 0 to 1 under the tightest of the joint limits divided by |Δq_j|: every
    joint keeps its limits, the joints are phase-synchronised, and a box of position
    limits containing both ends is kept.

    Parameters
    ----------
    q_start, q_goal : array-like, shape (nq,)
    velocity_limits, acceleration_limits : array-like, shape (nq,)
        Must be finite and positive.
    jerk_limits : array-like, shape (nq,), optional
        Infinite entries (the default) give an acceleration-limited move.
    time_step : float, optional
        When given, the duration is rounded up to a whole multiple of it.
    name : str
        Names the move in error messages and in the program.
    """

    def __init__(
        self,
        q_start,
        q_goal,
        velocity_limits,
        acceleration_limits,
        jerk_limits=None,
        time_step=None,
        name="move",
    ):
        self.name = name
        self.q_start = np.asarray(q_start, float).reshape(-1)
        self.q_goal = np.asarray(q_goal, float).reshape(-1)
        nq = self.q_start.size
        v = np.asarray(velocity_limits, float).reshape(-1)
        a = np.asarray(acceleration_limits, float).reshape(-1)
        j = (
            np.full(nq, np.inf)
            if jerk_limits is None
            else np.asarray(jerk_limits, float).reshape(-1)
        )
        for key, limits in (("velocity", v), ("acceleration", a)):
            if not np.all(np.isfinite(limits) & (limits > 0)):
                raise DrakeRelaxError(
                    f"{name}: needs finite, positive joint {key} limits "
                    f"(robot.{key}_limits), got {limits.tolist()}"
                )
        self.velocity_limits, self.acceleration_limits, self.jerk_limits = v, a, j
        self._delta = self.q_goal - self.q_start
        moving = np.abs(self._delta) > 0
        if not np.any(moving):
            self.duration, self._profile = 0.0, None
            return
        span = np.abs(self._delta[moving])
        limits = [float(np.min(x[moving] / span)) for x in (v, a, j)]
        duration = shortest_duration(1.0, *limits)
        if time_step:
            duration = math.ceil(duration / time_step - 1e-9) * time_step
        times, p, vel, acc, jerk = rest_to_rest_profile(1.0, *limits, duration=duration)
        self.duration = float(duration)
        self._profile = (times * (duration / times[-1]), p, vel, acc, jerk)

    def evaluate(self, t):
        """q, q̇, q̈, q⃛ at times ``t``: four arrays (N, nq), or (nq,) for a scalar time. The
        move is exactly at its start until 0 and exactly at rest at its goal from its
        duration on."""
        if np.ndim(t) == 0:
            return tuple(v[0] for v in self.evaluate([t]))
        t = np.atleast_1d(np.asarray(t, float))
        lam = np.zeros((4, t.size))
        if self._profile is not None:
            times, p, v, a, j = self._profile
            k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, j.size - 1)
            d = np.clip(t, 0.0, None) - times[k]
            jk = j[k]
            lam = np.vstack(
                [
                    p[k] + (v[k] + (0.5 * a[k] + jk * d / 6.0) * d) * d,
                    v[k] + (a[k] + 0.5 * jk * d) * d,
                    a[k] + jk * d,
                    jk,
                ]
            )
        out = lam[:, :, None] * self._delta
        out[0] += self.q_start
        before, after = t <= 0.0, t >= self.duration
        out[:, before | after] = 0.0
        out[0, before] = self.q_start
        out[0, after] = self.q_goal
        return tuple(out)


@dataclass
class Segment:
    """One part of a program: ``motion`` answers ``evaluate(t)`` for local times."""

    name: str
    start_s: float
    duration_s: float
    motion: object
    exact_ends: bool = False  #: starts and ends exactly at its end configurations

    def as_dict(self):
        return {
            "name": self.name,
            "start_s": float(self.start_s),
            "duration_s": float(self.duration_s),
        }


@dataclass
class ProgramSamples:
    """A program sampled on its grid: ``t`` (N,), ``q, qd, qdd, qddd`` (N, nq) and the
    name of the segment of each sample. A junction sample belongs to the approach or
    retract move, which ends or starts exactly at the via configuration."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray
    segment: list
    joint_names: list


class Program:
    """Segments played one after another: approach, motion, retract."""

    def __init__(self, segments, joint_names):
        self.segments = list(segments)
        self.joint_names = list(joint_names)
        last = self.segments[-1]
        self.duration = last.start_s + last.duration_s

    def segment(self, name):
        return next(s for s in self.segments if s.name == name)

    def sample(self, rate_hz):
        """Each segment on its own grid k / rate_hz from its start, each junction sample
        once: :class:`ProgramSamples`."""
        parts, names = [], []
        for index, segment in enumerate(self.segments):
            local = sample_times(segment.duration_s, rate_hz)
            previous = self.segments[index - 1] if index > 0 else None
            following = self.segments[index + 1] if index + 1 < len(self.segments) else None
            if previous is not None and (previous.exact_ends or not segment.exact_ends):
                local = local[1:]  # the junction sample is the previous segment's
            if following is not None and following.exact_ends and not segment.exact_ends:
                local = local[:-1]  # ... or the following one's
            parts.append((segment.start_s + local, *segment.motion.evaluate(local)))
            names += [segment.name] * local.size
        t, q, qd, qdd, qddd = (np.concatenate([p[k] for p in parts]) for k in range(5))
        return ProgramSamples(t, q, qd, qdd, qddd, names, self.joint_names)

    def as_dict(self):
        return [s.as_dict() for s in self.segments]


def robot_program(
    trajectory, home, velocity_limits, acceleration_limits, jerk_limits=None, sample_rate_hz=None
):
    """The whole program: approach from ``home``, the trajectory, retract to ``home``.

    Parameters
    ----------
    trajectory : JointTrajectory
        The effective motion; it starts at its first via configuration and ends at its
        last, at rest.
    home : array-like, shape (nq,)
    velocity_limits, acceleration_limits, jerk_limits : array-like, shape (nq,)
    sample_rate_hz : float, optional
        When given, the moves last whole sample periods.

    Returns
    -------
    Program
        Segments ``approach``, ``motion``, ``retract``.
    """
    step = 1.0 / sample_rate_hz if sample_rate_hz else None
    q_first, q_last = trajectory.via_q[0], trajectory.via_q[-1]
    limits = (velocity_limits, acceleration_limits, jerk_limits)
    approach = JointMove(home, q_first, *limits, time_step=step, name="approach")
    retract = JointMove(q_last, home, *limits, time_step=step, name="retract")
    t_motion = approach.duration
    t_retract = t_motion + trajectory.duration
    return Program(
        [
            Segment("approach", 0.0, approach.duration, approach, exact_ends=True),
            Segment("motion", t_motion, trajectory.duration, trajectory),
            Segment("retract", t_retract, retract.duration, retract, exact_ends=True),
        ],
        trajectory.joint_names,
    )
