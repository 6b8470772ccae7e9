"""What :func:`~drakerelax.testing.checks.check_result` found: the report and its
``assert_*`` methods (each raises ``AssertionError`` with one line per problem naming the
joint, time, value and limit)."""

import unittest
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

from drakerelax.check.clearance import TOL_M as CLEARANCE_TOL_M


class UncheckedBoundWarning(UserWarning):
    """A saved result passed a check that left out a bound no joint has."""


@dataclass
class Finding:
    """One problem found by the check.

    ``kind`` is ``position``, ``velocity``, ``acceleration`` (joint limits on the grid),
    ``via_point``, ``cost``, ``trajectory`` (the files disagree with each other),
    ``file``, ``collision`` or ``envelope`` (summary.json's shortest traversal
    not found again by toppra on trajectory.csv).
    """

    kind: str
    message: str
    joint: Optional[str] = None
    time: Optional[float] = None
    value: Optional[float] = None
    limit: Optional[float] = None

    def __str__(self):
        return self.message


@dataclass
class ViaPointCheck:
    """A via-point re-derived by forward kinematics of its saved q."""

    index: int
    time: float  #: s, on trajectory.csv's clock
    q: np.ndarray
    inside: bool
    why: str  #: which bound it breaks, or ""


@dataclass
class Clearance:
    """The signed distance on the grid of the pair nearest its own margin (robot–obstacle:
    ``clearance.min_distance``; robot–robot: ``clearance.self_min_distance``), from
    :func:`~drakerelax.testing.checks.clearance_hook`."""

    min_distance_m: float
    pair: str
    time_s: float
    required_m: float  #: the margin of ``pair``
    self_pair: bool = False  #: ``pair`` is the robot against itself

    def __str__(self):
        against = "the robot against itself" if self.self_pair else "an obstacle"
        return (
            f"{1e3 * self.min_distance_m:.2f} mm ({self.pair} at t = {self.time_s:.3f} s), "
            f"margin {1e3 * self.required_m:.0f} mm ({against})"
        )


@dataclass
class CheckReport:
    """What :func:`check_result` re-derived from a saved result.

    Attributes
    ----------
    scenario_name : str
    out_dir : Path
    joint_names : list of str
    t : ndarray, shape (N,)
        The time column of trajectory.csv (s).
    q, qd, qdd : ndarray, shape (N, nq)
        Positions as saved; velocities and accelerations by finite differences.
    segment : list of str or None
        The ``segment`` column of a robot program.
    via_points : list of ViaPointCheck
    limit_violations : list of Violation
        Joint limits broken on the grid (``kind, joint, time, value, limit``).
    cost_name, units : str
    reported_cost : float
    cost : float or None
        The re-derived cost (None when the cost cannot be re-derived).
    cost_at : tuple (joint, time) or None
        Where a max cost occurs.
    clearance : Clearance or None
    findings : list of Finding
        Every problem (limits, via-points, cost, files, collisions).
    notes : list of str
        What was not checked and why.
    verified : list of str
        What was checked, one line each (printed by ``str(report)``).
    unchecked : list of str
        Joint bounds that no joint of the robot has (``acceleration`` for a URDF without
        the scenario's ``robot.acceleration_limits``), re-derived from the model: the
        result was not checked against them. A finding of kind ``unchecked`` when one
        was required.
    """

    scenario_name: str
    out_dir: Path
    joint_names: list
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    segment: Optional[list]
    via_points: list
    limit_violations: list
    cost_name: str
    units: str
    reported_cost: float
    cost: Optional[float]
    cost_at: Optional[tuple]
    clearance: Optional[Clearance] = None
    findings: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    verified: list = field(default_factory=list)
    unchecked: list = field(default_factory=list)

    @property
    def ok(self):
        """No finding at all."""
        return not self.findings

    def __str__(self):
        head = f"{self.scenario_name} ({self.out_dir}): " + (
            "ok" if self.ok else f"{len(self.findings)} problem(s)"
        )
        lines = [head] + [f"  {f}" for f in self.findings] + [f"  note: {n}" for n in self.notes]
        return "\n".join(lines + [f"  checked: {v}" for v in self.verified])

    def _fail(self, what, findings):
        if findings:
            lines = [f"{self.scenario_name}: {what}:"] + [f"  {f}" for f in findings[:20]]
            if len(findings) > 20:
                lines.append(f"  ... {len(findings) - 20} more")
            raise AssertionError("\n".join(lines))

    def assert_feasible(self):
        """Joint position, velocity and acceleration limits hold on every row (and no
        collision when the clearance was checked). A bound that no joint has is not
        checked: an :class:`UncheckedBoundWarning` says so, and a failure when it was
        required (``feasibility.require``, ``check_result(..., require=...)``)."""
        kinds = ("position", "velocity", "acceleration", "collision", "unchecked")
        self._fail("not feasible", [f for f in self.findings if f.kind in kinds])
        required = {f.joint for f in self.findings if f.kind == "unchecked"}
        for kind in self.unchecked:
            if kind not in required:
                note = next((n for n in self.notes if n.startswith(f"{kind}:")), kind)
                warnings.warn(UncheckedBoundWarning(f"{self.scenario_name}: {note}"), stacklevel=2)

    def assert_inside(self):
        """Every via-point's saved q puts the tool inside its volume (forward kinematics),
        and the trajectory passes through it."""
        kinds = ("via_point", "trajectory")
        self._fail("via-points not inside", [f for f in self.findings if f.kind in kinds])

    def assert_cost_at_most(self, limit):
        """The re-derived cost is at most ``limit`` (and agrees with the reported one)."""
        findings = [f for f in self.findings if f.kind == "cost"]
        if self.cost is None:
            raise AssertionError(
                f"{self.scenario_name}: cost '{self.cost_name}' cannot be re-derived"
            )
        if self.cost > limit:
            joint, time = self.cost_at or ("", float("nan"))
            where = f" ({joint} at t = {time:.3f} s)" if joint else ""
            findings.insert(
                0,
                Finding(
                    "cost",
                    f"{self.cost_name} re-derived from trajectory.csv: {self.cost:.6g} "
                    f"{self.units}{where} beyond limit {limit:.6g}",
                    joint,
                    time,
                    self.cost,
                    limit,
                ),
            )
        self._fail("cost too high", findings)

    def assert_clearance(self, min_distance=None):
        """The robot keeps ``min_distance`` (default: each pair's margin in the scenario)
        from every obstacle, and from itself with ``self_collision``.

        Skips the test (``unittest.SkipTest``, which pytest reports as a skip) when the
        clearance was not checked, saying why.
        """
        if self.clearance is None:
            why = next((n for n in self.notes if n.startswith("clearance")), "clearance")
            raise unittest.SkipTest(why)
        c = self.clearance
        required = c.required_m if min_distance is None else float(min_distance)
        if c.min_distance_m < required - CLEARANCE_TOL_M:
            self._fail(
                "clearance too small",
                [
                    Finding(
                        "collision",
                        f"clearance of {c.pair} at t = {c.time_s:.3f} s: "
                        f"{c.min_distance_m:.6g} m below limit {required:.6g} m",
                        c.pair,
                        c.time_s,
                        c.min_distance_m,
                        required,
                    )
                ],
            )
