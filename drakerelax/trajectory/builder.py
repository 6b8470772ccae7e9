"""The trajectory builder (the paper's GetTraj, §4.1) and the joint trajectory it returns.

IK gives the joint configurations q_1..q_n at the via-points only. They are joined by a
joint cubic spline Q(λ) over evenly spread λ_i = i/(n−1). The tool point's distance
along Q, accumulated on a dense λ grid by forward kinematics, gives the normalised arc
length σ(λ) ∈ [0, 1]; the joint path is re-splined over σ, Q̃(σ) = Q(λ(σ)), and composed
with the motion law: q(t) = Q̃(s(t)). Derivatives follow from the chain rule,

    q̇ = Q̃' ṡ,   q̈ = Q̃'' ṡ² + Q̃' s̈,   q⃛ = Q̃''' ṡ³ + 3 Q̃'' ṡ s̈ + Q̃' s⃛.

Why the re-spline passes through every dense sample, with the via-points among them:
Q''' jumps at each via-point (a cubic spline is only C²), and so does Q̃'''. A cubic
spline whose knots include those jump points can represent them, and its third
derivative converges to the true one as the grid is refined; one through a few knots
smooths the jumps away and underestimates the jerk by 10 % or more.
"""

import math

import numpy as np
from scipy.interpolate import CubicSpline

from drakerelax.errors import DrakeRelaxError


class Samples:
    """A trajectory sampled on a time grid: ``t`` (N,) and ``q, qd, qdd, qddd`` (N, nq)."""

    def __init__(self, t, q, qd, qdd, qddd, joint_names):
        self.t, self.q, self.qd, self.qdd, self.qddd = t, q, qd, qdd, qddd
        self.joint_names = joint_names


def sample_times(duration, rate_hz):
    """t = k / rate_hz from 0 up to T inclusive (T itself added when off the grid)."""
    count = duration * rate_hz
    n = int(math.floor(count + 1e-9))
    t = np.arange(n + 1) / rate_hz
    if count - n > 1e-9:
        t = np.append(t, duration)
    return t


class JointTrajectory:
    """q(t) = Q̃(s(t)) with analytic derivatives.

    Attributes
    ----------
    duration : float
    joint_names : list of str
    via_q : ndarray, shape (n, nq)
        The via-point configurations the trajectory passes through.
    via_sigma : ndarray, shape (n,)
        Normalised arc length of each via-point.
    path_length : float
        Tool-point path length in m.
    """

    def __init__(self, path_spline, motion_law, via_q, via_sigma, path_length, joint_names):
        self._path = path_spline
        self.motion_law = motion_law
        self.duration = motion_law.duration
        self.via_q = via_q
        self.via_sigma = via_sigma
        self.path_length = path_length
        self.joint_names = joint_names
        self._via_times = None

    def with_motion_law(self, motion_law):
        """The same joint path under another motion law (the path does not depend on it,
        as long as the duration, which sets the dense grid, is the same)."""
        if abs(motion_law.duration - self.duration) > 1e-12:
            raise DrakeRelaxError(
                "motion law: a new law must keep the duration "
                f"{self.duration:g} s, got {motion_law.duration:g} s"
            )
        return JointTrajectory(
            self._path, motion_law, self.via_q, self.via_sigma, self.path_length, self.joint_names
        )

    def path(self, sigma, order=0):
        """The joint path Q̃ (or its ``order``-th derivative) at arc lengths ``sigma``."""
        return self._path(np.clip(sigma, 0.0, 1.0), order)

    def path_derivatives(self, sigma):
        """Q̃ and its first three derivatives at arc lengths ``sigma``, each (N, nq),
        in one pass over the pieces of the spline: one interval search, not four."""
        x, c = self._path.x, self._path.c
        sigma = np.clip(np.asarray(sigma, float), 0.0, 1.0)
        piece = np.clip(np.searchsorted(x, sigma, side="right") - 1, 0, len(x) - 2)
        h = (sigma - x[piece])[:, None]
        c3, c2, c1, c0 = c[0, piece], c[1, piece], c[2, piece], c[3, piece]
        return (
            ((c3 * h + c2) * h + c1) * h + c0,
            (3.0 * c3 * h + 2.0 * c2) * h + c1,
            6.0 * c3 * h + 2.0 * c2,
            6.0 * c3,
        )

    def evaluate(self, t):
        """q, q̇, q̈, q⃛ at the times ``t``: four arrays of shape (N, nq)."""
        s, sd, sdd, sddd = self.motion_law.evaluate(t)
        Q0, Q1, Q2, Q3 = self.path_derivatives(s)
        sd_, sdd_, sddd_ = sd[:, None], sdd[:, None], sddd[:, None]
        return (
            Q0,
            Q1 * sd_,
            Q2 * sd_**2 + Q1 * sdd_,
            Q3 * sd_**3 + 3.0 * Q2 * sd_ * sdd_ + Q1 * sddd_,
        )

    def positions(self, t):
        return self.path(self.motion_law.evaluate(t)[0])

    def sample(self, rate_hz):
        """The trajectory on the grid t = k / rate_hz, 0 ≤ t ≤ T, as :class:`Samples`."""
        t = sample_times(self.duration, rate_hz)
        return Samples(t, *self.evaluate(t), self.joint_names)

    @property
    def via_times(self):
        """Time t_i at which each via-point is reached: s(t_i) = σ_i."""
        if self._via_times is None:
            times = self.motion_law.time_at(self.via_sigma)
            times[0], times[-1] = 0.0, self.duration
            self._via_times = times
        return self._via_times


class Resolution:
    """Resolutions of the builder, as multiples of the paper's defaults.

    ``arc_length`` refines the dense λ grid on which σ is accumulated (the paper's step
    1/(f·T)); ``respline`` is the number of dense samples per re-spline knot interval
    divided into it: 1 puts a knot at every dense sample, 2 at every second, and so on.
    """

    def __init__(self, arc_length=1, respline=1):
        self.arc_length = int(arc_length)
        self.respline = int(respline)


def build_trajectory(robot, via_q, motion_law, sample_rate_hz, resolution=None):
    """Build q(t) through the via configurations under the motion law (GetTraj).

    Parameters
    ----------
    robot : Robot
    via_q : array-like, shape (n, nq)
        IK solutions at the via-points, n ≥ 2.
    motion_law : MotionLaw
    sample_rate_hz : float
        Sets the dense grid: step 1/(f·T) in λ, as in the paper.
    resolution : Resolution, optional

    Returns
    -------
    JointTrajectory
    """
    resolution = resolution or Resolution()
    via_q = np.asarray(via_q, float)
    n = via_q.shape[0]
    if n < 2:
        raise DrakeRelaxError("path: needs at least 2 via-points")
    lam = np.linspace(0.0, 1.0, n)
    joint_path = CubicSpline(lam, via_q, axis=0)
    # Dense λ grid with every via-point on it, at least f·T steps over the path.
    per_segment = max(2, math.ceil(sample_rate_hz * motion_law.duration / (n - 1)))
    per_segment *= resolution.arc_length
    lam_dense = np.linspace(0.0, 1.0, (n - 1) * per_segment + 1)
    q_dense = joint_path(lam_dense)
    q_dense[::per_segment] = via_q  # exact at the via-points, not just to round-off
    p_dense = robot.tool_positions(q_dense)
    steps = np.linalg.norm(np.diff(p_dense, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    length = float(arc[-1])
    if not length > 1e-9:
        raise DrakeRelaxError("path: the tool point does not move (zero path length)")
    if np.any(steps <= 1e-12 * length):
        segment = int(np.flatnonzero(steps <= 1e-12 * length)[0]) // per_segment
        raise DrakeRelaxError(
            f"path: the tool point stands still between via-points "
            f"{segment} and {segment + 1}; the arc length cannot "
            "parameterise it"
        )
    sigma = arc / length
    keep = slice(None, None, resolution.respline) if resolution.respline > 1 else slice(None)
    knots_sigma, knots_q = sigma[keep], q_dense[keep]
    if knots_sigma[-1] != 1.0:
        knots_sigma = np.append(knots_sigma, 1.0)
        knots_q = np.vstack([knots_q, q_dense[-1]])
    path_spline = CubicSpline(knots_sigma, knots_q, axis=0)
    return JointTrajectory(
        path_spline, motion_law, via_q, sigma[::per_segment], length, robot.joint_names
    )
