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
from scipy.interpolate import CubicSpline, PPoly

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

    def evaluate(self, t):
        """q, q̇, q̈, q⃛ at the times ``t``: four arrays of shape (N, nq) for N times, of
        shape (nq,) for a scalar time (as scipy's splines answer)."""
        scalar = np.ndim(t) == 0
        t = np.atleast_1d(np.asarray(t, float))
        x, c = self._path.x[None], self._path.c[None]
        values = tuple(v[0] for v in _sample(x, c, law_values(self.motion_law, t))[0])
        return tuple(v[0] for v in values) if scalar else values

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


def _dense_layout(n, per_segment):
    """The dense λ grid of ``n`` via-points and the linear map from the via
    configurations to the joint spline's values there, (D, n); cached per path size.

    The not-a-knot spline through (λ_i, q_i) is linear in the q_i, so its dense samples
    are ``M @ via_q``; M is the spline of each unit vector, built once by scipy itself.
    The rows at the via-points are exact unit rows, so the samples there are the via
    configurations themselves."""
    key = (n, per_segment)
    if key not in _LAYOUTS:
        lam = np.linspace(0.0, 1.0, n)
        lam_dense = np.linspace(0.0, 1.0, (n - 1) * per_segment + 1)
        M = CubicSpline(lam, np.eye(n), axis=0)(lam_dense)
        M[::per_segment] = np.eye(n)
        _LAYOUTS[key] = M
    return _LAYOUTS[key]


_LAYOUTS = {}


def _not_a_knot(x, y):
    """Coefficients of the not-a-knot cubic splines through (x[k], y[k]) for every k.

    Parameters
    ----------
    x : ndarray, shape (K, m)
        Strictly increasing knots of each spline, m ≥ 4.
    y : ndarray, shape (K, m, nq)

    Returns
    -------
    c : ndarray, shape (K, 4, m - 1, nq)
        ``c[k]`` in scipy's PPoly layout (highest power first): scipy's ``CubicSpline``
        (not-a-knot at both ends) to round-off, by :func:`kernels.not_a_knot`.
    ok : ndarray of bool, shape (K,)
        False where spline k's system is singular or its slopes are not finite.
    """
    from drakerelax.trajectory import kernels  # numba: imported where it is first needed

    x = np.ascontiguousarray(x, float)
    y = np.ascontiguousarray(y, float)
    K, m, nq = y.shape
    c = np.empty((K, 4, m - 1, nq))
    ok = kernels.not_a_knot(x, y, c)
    return c, ok


def _sample(x, c, law_values):
    """q, q̇, q̈, q⃛ (a list of four (K, N, nq)) of the K splines (x, c) under the motion
    law's ``law_values`` s, ṡ, ṡ², ṡ³, s̈, s⃛ (each (N,)), and their extrema per joint
    (K, 4, 2, nq), min then max, by :func:`kernels.sample`."""
    from drakerelax.trajectory import kernels

    x, c = np.ascontiguousarray(x, float), np.ascontiguousarray(c, float)
    K, N, nq = x.shape[0], law_values[0].shape[0], c.shape[3]
    out = [np.empty((K, N, nq)) for _ in range(4)]
    extrema = np.empty((K, 4, 2, nq))
    kernels.sample(x, c, *law_values, *out, extrema)
    return out, extrema


def law_values(motion_law, t):
    """s, ṡ, ṡ², ṡ³, s̈, s⃛ of ``motion_law`` at the times ``t``, each (N,): what
    :func:`_sample` composes a path with."""
    s, sd, sdd, sddd = (np.ascontiguousarray(v, float) for v in motion_law.evaluate(t))
    return s, sd, sd**2, sd**3, sdd, sddd


class PathBatch:
    """K joint paths Q̃_k(σ) of one size, as stacked arrays (the builder's output).

    Attributes
    ----------
    x : ndarray, shape (K, m)
        Knots (normalised arc length) of each re-spline.
    c : ndarray, shape (K, 4, m - 1, nq)
        Their cubic coefficients, scipy's PPoly layout per path.
    via_q : ndarray, shape (K, n, nq)
    via_sigma : ndarray, shape (K, n)
    length : ndarray, shape (K,)
        Tool-point path lengths in m.
    errors : list of (DrakeRelaxError or None)
        Why path k could not be built (its arrays then hold a placeholder).
    """

    def __init__(self, x, c, via_q, via_sigma, length, errors):
        self.x, self.c, self.via_q = x, c, via_q
        self.via_sigma, self.length, self.errors = via_sigma, length, errors

    def trajectory(self, k, motion_law, joint_names):
        """Path k under ``motion_law`` as a :class:`JointTrajectory`."""
        if self.errors[k] is not None:
            raise self.errors[k]
        spline = PPoly.construct_fast(self.c[k], self.x[k])
        return JointTrajectory(
            spline,
            motion_law,
            self.via_q[k],
            self.via_sigma[k],
            float(self.length[k]),
            joint_names,
        )

    def sample(self, law_values):
        """q, q̇, q̈, q⃛ of every path on the grid where the motion law takes
        ``law_values`` (s, ṡ, ṡ², ṡ³, s̈, s⃛, from :func:`law_values`): a list of four
        arrays (K, N, nq), as :meth:`JointTrajectory.evaluate` computes them path by
        path, and the extrema of each per joint (K, 4, 2, nq), min then max."""
        return _sample(self.x, self.c, law_values)


def build_paths(robot, via_q, duration, sample_rate_hz, resolution=None):
    """Build the joint paths Q̃(σ) of K sets of via configurations at once (GetTraj).

    Parameters
    ----------
    robot : Robot
    via_q : array-like, shape (K, n, nq)
        IK solutions at the via-points of each path, n ≥ 2.
    duration : float
        The motion law's duration T (with the rate it sets the dense grid).
    sample_rate_hz : float
        Sets the dense grid: step 1/(f·T) in λ, as in the paper.
    resolution : Resolution, optional

    Returns
    -------
    PathBatch
        A path that cannot be parameterised by arc length has its error in ``errors``.
    """
    resolution = resolution or Resolution()
    via_q = np.asarray(via_q, float)
    K, n, nq = via_q.shape
    if n < 2:
        raise DrakeRelaxError("path: needs at least 2 via-points")
    # Dense λ grid with every via-point on it, at least f·T steps over the path.
    per_segment = max(2, math.ceil(sample_rate_hz * duration / (n - 1)))
    per_segment *= resolution.arc_length
    M = _dense_layout(n, per_segment)
    D = M.shape[0]
    q_dense = np.matmul(M, via_q)  # (K, D, nq)
    p_dense = robot.tool_positions(q_dense.reshape(K * D, nq)).reshape(K, D, 3)
    sigma, length, shortest = _arc_length(p_dense)
    errors = [None] * K
    for k in np.flatnonzero(~(length > 1e-9) | (shortest <= 1e-12 * length)):
        errors[k] = _degenerate(p_dense[k], length[k], per_segment)
        sigma[k], length[k] = np.linspace(0.0, 1.0, D), 1.0  # a placeholder that solves
    keep = slice(None, None, resolution.respline)
    knots_sigma, knots_q = sigma[:, keep], q_dense[:, keep]
    if (D - 1) % resolution.respline:
        knots_sigma = np.concatenate([knots_sigma, np.ones((K, 1))], axis=1)
        knots_q = np.concatenate([knots_q, q_dense[:, -1:]], axis=1)
    if knots_sigma.shape[1] >= 4:
        c, ok = _not_a_knot(knots_sigma, knots_q)
        for k in np.flatnonzero(~ok):
            errors[k] = errors[k] or DrakeRelaxError("path: the re-spline's system is singular")
    else:  # too few knots for the not-a-knot system: scipy's own special cases
        c = np.stack([CubicSpline(xk, yk, axis=0).c for xk, yk in zip(knots_sigma, knots_q)])
    return PathBatch(knots_sigma, c, via_q, sigma[:, ::per_segment], length, errors)


def _arc_length(p):
    """σ (K, D), the normalised arc length along each of the K polylines p (K, D, 3), the
    lengths (K,) and each one's shortest step (K,), by :func:`kernels.arc_length`."""
    from drakerelax.trajectory import kernels

    sigma = np.empty(p.shape[:2])
    length, shortest = np.empty(p.shape[0]), np.empty(p.shape[0])
    kernels.arc_length(np.ascontiguousarray(p), sigma, length, shortest)
    return sigma, length, shortest


def _degenerate(p, length, per_segment):
    """The error of a path whose tool point does not move, or stands still somewhere."""
    if not length > 1e-9:
        return DrakeRelaxError("path: the tool point does not move (zero path length)")
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    segment = int(np.flatnonzero(steps <= 1e-12 * length)[0]) // per_segment
    return DrakeRelaxError(
        f"path: the tool point stands still between via-points "
        f"{segment} and {segment + 1}; the arc length cannot "
        "parameterise it"
    )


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
    via_q = np.asarray(via_q, float)
    if via_q.ndim != 2 or via_q.shape[0] < 2:
        raise DrakeRelaxError("path: needs at least 2 via-points")
    paths = build_paths(robot, via_q[None], motion_law.duration, sample_rate_hz, resolution)
    return paths.trajectory(0, motion_law, robot.joint_names)
