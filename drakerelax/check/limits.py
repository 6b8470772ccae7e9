"""Feasibility of a sampled joint trajectory: position, velocity and acceleration limits.

Every violation is reported once per maximal run of consecutive grid samples beyond the
same limit, at the run's worst sample, as ``{kind, joint, time, value, limit}``.
"""

import weakref
from dataclasses import asdict, dataclass, field

import numpy as np

#: Relative slack on the limits, so that round-off at a bound is not a violation.
_SLACK = 1e-9
#: The joint bounds a trajectory is checked against, as ``feasibility.require`` names them.
BOUND_KINDS = ("position", "velocity", "acceleration")
#: Where each bound comes from, for the messages when no joint has one.
_SOURCES = {
    "position": "no joint of the model has position limits (all continuous)",
    "velocity": "no joint of the model has a velocity limit",
    "acceleration": "the model has no acceleration limits and the scenario gives none "
    "(robot.acceleration_limits)",
}


def unchecked_bounds(robot):
    """The bounds of :data:`BOUND_KINDS` that no joint has (every entry infinite): the
    result cannot be checked against them, and says so (``unchecked``)."""
    bounds = {
        "position": np.minimum(-robot.position_lower, robot.position_upper),
        "velocity": robot.velocity_limits,
        "acceleration": robot.acceleration_limits,
    }
    return [kind for kind in BOUND_KINDS if not np.any(np.isfinite(bounds[kind]))]


def unchecked_note(kind):
    """One line saying that ``kind`` is not checked, and why."""
    return f"{kind}: not checked: {_SOURCES[kind]}"


def check_required(require, unchecked, where="feasibility.require"):
    """Raise (one line naming ``where``) when a bound in ``require`` is unchecked or
    not one of :data:`BOUND_KINDS`; returns ``require`` as a list."""
    from drakerelax.errors import ScenarioError

    require = list(require or [])
    for kind in require:
        if kind not in BOUND_KINDS:
            raise ScenarioError(
                f"{where}: unknown bound '{kind}' (known: {', '.join(BOUND_KINDS)})"
            )
        if kind in unchecked:
            raise ScenarioError(f"{where}: {kind} is required, but {_SOURCES[kind]}")
    return require


@dataclass
class Violation:
    kind: str  # "position", "velocity", "acceleration" or "collision"
    joint: str  # the joint; for a collision, the robot's geometry
    time: float  # s
    value: float  # rad, rad/s, rad/s² (m... for prismatic joints); collision: distance, m
    limit: float  # the bound that is broken, with its sign; collision: the margin, m
    pair: tuple = ()  # collision: the two geometries (robot's first)

    def as_dict(self):
        out = asdict(self)
        if self.kind == "collision":
            out["pair"] = list(self.pair)
        else:
            del out["pair"]
        return out

    def __str__(self):
        if self.kind == "collision":
            between = " and ".join(self.pair) if self.pair else "the robot and an obstacle"
            return (
                f"collision: clearance between {between} at t = {self.time:.3f} s is "
                f"{self.value:.4g} m, below the margin {self.limit:.4g} m"
            )
        return (
            f"{self.kind} of {self.joint} at t = {self.time:.3f} s: {self.value:.6g} "
            f"beyond limit {self.limit:.6g}"
        )


@dataclass
class Feasibility:
    violations: list = field(default_factory=list)

    @property
    def ok(self):
        return not self.violations

    def __bool__(self):
        return self.ok

    def summary(self, limit=5):
        if self.ok:
            return "feasible"
        lines = [str(v) for v in self.violations[:limit]]
        more = len(self.violations) - limit
        if more > 0:
            lines.append(f"... and {more} more")
        return "; ".join(lines)


def _runs(mask):
    """Start and stop indices of the runs of True in a 1-D boolean array."""
    padded = np.concatenate([[False], mask, [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    return edges[0::2], edges[1::2]


def _slack(limit):
    """How far beyond a bound (scalar or per joint) a value may go before it counts."""
    return _SLACK * np.maximum(1.0, np.abs(np.where(np.isfinite(limit), limit, 0.0)))


def _collect(violations, kind, t, values, limit, joint, sign):
    excess = sign * (values - limit)
    mask = excess > _slack(limit)
    for start, stop in zip(*_runs(mask)):
        worst = start + int(np.argmax(excess[start:stop]))
        violations.append(
            Violation(kind, joint, float(t[worst]), float(values[worst]), float(limit))
        )


def _all_within(samples, robot):
    """Quick test over all joints at once; the run-by-run report only when it fails."""

    def within(values, lower, upper):
        return np.all(values <= upper + _slack(upper)) and np.all(values >= lower - _slack(lower))

    return (
        within(samples.q, robot.position_lower, robot.position_upper)
        and within(samples.qd, -robot.velocity_limits, robot.velocity_limits)
        and within(samples.qdd, -robot.acceleration_limits, robot.acceleration_limits)
    )


def within_limits_many(extrema, robot):
    """The quick test of :func:`check_limits` on K candidates at once, from extremes.

    Parameters
    ----------
    extrema : ndarray, shape (K, ≥ 3, 2, nq)
        The smallest ([:, o, 0]) and largest ([:, o, 1]) sample per joint of q (o = 0),
        q̇ (1) and q̈ (2), as the builder's sampling returns them.
    robot : Robot

    Returns
    -------
    ndarray of bool, shape (K,)
        True where candidate k keeps every limit (then its report is empty); a nan
        sample fails, as it does in :func:`check_limits`.
    """
    low, high = _quick_bounds(robot)
    return np.all(extrema[:, :3, 1] <= high, axis=(1, 2)) & np.all(
        extrema[:, :3, 0] >= low, axis=(1, 2)
    )


def _quick_bounds(robot):
    """The bounds of :func:`_all_within`, slack included, as two (3, nq) arrays (q, q̇,
    q̈ rows); cached per robot while its limit arrays stay the same objects."""
    limits = (robot.position_lower, robot.position_upper, robot.velocity_limits)
    limits += (robot.acceleration_limits,)
    cached = _BOUNDS.get(robot)
    if cached is None or any(a is not b for a, b in zip(cached[0], limits)):
        lower = [robot.position_lower, -robot.velocity_limits, -robot.acceleration_limits]
        upper = [robot.position_upper, robot.velocity_limits, robot.acceleration_limits]
        low = np.array([b - _slack(b) for b in lower])
        high = np.array([b + _slack(b) for b in upper])
        cached = _BOUNDS[robot] = (limits, (low, high))
    return cached[1]


_BOUNDS = weakref.WeakKeyDictionary()


def check_limits(samples, robot):
    """Check joint position, velocity and acceleration limits on the sample grid.

    Parameters
    ----------
    samples : Samples
    robot : Robot
        Provides ``position_lower/upper``, ``velocity_limits``, ``acceleration_limits``
        (infinite entries are not checked).

    Returns
    -------
    Feasibility
    """
    if _all_within(samples, robot):
        return Feasibility([])
    violations = []
    bounds = (
        ("position", samples.q, robot.position_lower, robot.position_upper),
        ("velocity", samples.qd, -robot.velocity_limits, robot.velocity_limits),
        ("acceleration", samples.qdd, -robot.acceleration_limits, robot.acceleration_limits),
    )
    for kind, values, lower, upper in bounds:
        for limit, sign in ((upper, +1), (lower, -1)):
            # All joints at once; the run-by-run report only for the joints that break
            # this bound (an infinite bound never does).
            broken = np.flatnonzero(np.any(sign * (values - limit) > _slack(limit), axis=0))
            for j in broken:
                joint = samples.joint_names[j]
                _collect(violations, kind, samples.t, values[:, j], limit[j], joint, sign)
    violations.sort(key=lambda v: (v.time, v.joint, v.kind))
    return Feasibility(violations)
