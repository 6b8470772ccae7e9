"""The IK branches at via-point 0 and the one a scenario without ``robot.q_seed`` takes.

Where the arm has a closed form (:class:`~drakerelax.robot.OrthoParallelIK`), every one of
its branches at the first volume's nominal pose within the joint limits is a candidate;
otherwise a seeded multi-start of the via-point IK (Drake's InverseKinematics) from
random configurations within the limits gives them (distinct solutions only). Each
candidate is chained over the nominal path, exactly as the optimiser's initial path is
(every via-point warm-started from the previous one), and scored by the scenario's cost:
the branch a scenario takes without ``q_seed`` is the cheapest one whose chain reaches
every via-point, among those whose nominal path keeps the joint limits and the clearance
(the search's conservative check, obstacles and self) when any does.
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from drakerelax.check.clearance import ClearanceCheck
from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.evaluation.evaluator import Evaluator
from drakerelax.robot.ik import solve_via_point

#: Random starts of the Drake multi-start (seeded: the same branches every run).
MULTI_STARTS = 24
SEED = 0
#: Two solutions closer than this (rad, max over joints) are one branch.
SAME_BRANCH_TOL = 1e-3
#: Nominal costs this close (relative) are a tie.
TIE_RTOL = 1e-6


@dataclass
class Branch:
    """One IK branch at via-point 0 and its chain over the nominal path."""

    index: int
    label: str  #: "analytic branch 5" or "multi-start 3"
    q0: np.ndarray  #: the configuration at via-point 0
    reaches: bool  #: the chain reaches every via-point
    cost: float  #: nominal cost (nan when the chain breaks)
    failed_at: Optional[int] = None  #: the via-point where the chain breaks
    why: str = ""
    feasible: Optional[bool] = None  #: the nominal path within the joint limits
    clear: Optional[bool] = None  #: the nominal path keeps the clearance (None: unchecked)

    def line(self, units=""):
        q = "[" + ", ".join(f"{v:.4f}" for v in self.q0) + "]"
        if self.reaches:
            limits = "within limits" if self.feasible else "breaks joint limits"
            if self.clear is not None:
                limits += ", keeps the clearance" if self.clear else ", collides"
            return f"{self.index}: {self.label}: q_seed {q}: reaches every via-point, " + (
                f"nominal cost {self.cost:.6g} {units} ({limits})"
            )
        return f"{self.index}: {self.label}: q_seed {q}: chain breaks at via-point {self.failed_at}"


def _wrap_into_limits(q, lower, upper):
    """q with each joint shifted by whole turns into its limits (nearest 0), or None."""
    q = np.array(q, float)
    for j in range(q.size):
        if lower[j] <= q[j] <= upper[j]:
            continue
        shifted = q[j] + 2 * math.pi * np.arange(-2, 3)
        inside = shifted[(shifted >= lower[j]) & (shifted <= upper[j])]
        if inside.size == 0:
            return None
        q[j] = inside[np.argmin(np.abs(inside))]
    return q


def _distinct(candidates):
    out = []
    for label, q in candidates:
        if all(np.max(np.abs(q - other)) > SAME_BRANCH_TOL for _, other in out):
            out.append((label, q))
    return out


def ik_candidates(robot, volume):
    """``[(label, q)]``: IK solutions at ``volume``'s nominal pose within the limits."""
    X = volume.nominal_pose
    analytic = robot.analytic_ik if robot.ik != "drake" else None
    candidates = []
    if analytic is not None:
        for b, q in enumerate(analytic.solve_all(X)):
            if np.any(np.isnan(q)):
                continue
            q = _wrap_into_limits(q, robot.position_lower, robot.position_upper)
            if q is not None and not volume.why_outside(robot.tool_pose(q)):
                candidates.append((f"analytic branch {b}", q))
        return _distinct(candidates)
    rng = np.random.default_rng(SEED)
    lower = np.where(np.isfinite(robot.position_lower), robot.position_lower, -math.pi)
    upper = np.where(np.isfinite(robot.position_upper), robot.position_upper, math.pi)
    u0 = volume.nominal_parameters
    for k in range(MULTI_STARTS):
        start = rng.uniform(lower, upper) if k else 0.5 * (lower + upper)
        try:
            q = solve_via_point(robot, volume, u0, start, 0)
        except DrakeRelaxError:
            continue
        candidates.append((f"multi-start {k}", q))
    return _distinct(candidates)


def seed_branches(robot, volumes, motion_law, cost, sample_rate_hz, clearance=None):
    """Every IK branch at via-point 0, each chained over the nominal path; with
    ``clearance`` (a ClearanceSpec), each nominal path checked for collisions too.

    Returns
    -------
    list of Branch
        In the order found; :func:`choose_branch` picks one.
    """
    branches = []
    for index, (label, q0) in enumerate(ik_candidates(robot, volumes[0])):
        evaluator = Evaluator(robot, volumes, motion_law, cost, sample_rate_hz, q0)
        if clearance is not None:
            evaluator.clearance = ClearanceCheck(robot, clearance, sample_rate_hz)
        try:
            nominal = evaluator.initial()
        except DrakeRelaxError as error:
            failed = getattr(error, "index", None)
            branches.append(Branch(index, label, q0, False, math.nan, failed, str(error)))
            continue
        kinds = {v.kind for v in nominal.feasibility.violations}
        branches.append(
            Branch(
                index, label, q0, True, float(nominal.cost),
                feasible=not (kinds - {"collision"}),
                clear=None if clearance is None else "collision" not in kinds,
            )
        )  # fmt: skip
    return branches


def choose_branch(branches, lower, upper):
    """The cheapest branch whose chain reaches every via-point (first among those within
    the joint limits and clear of collisions, then within the limits, then clear, when
    any is); ScenarioError when none reaches them all.
    ``lower``, ``upper``: the joint position limits, for ties."""
    complete = [b for b in branches if b.reaches]
    if not complete:
        tried = len(branches)
        raise ScenarioError(
            f"robot.q_seed: not given, and none of the {tried} IK branches at via-point 0 "
            "reaches every via-point (drakerelax seed SCENARIO lists them)"
        )
    feasible = (
        [b for b in complete if b.feasible and b.clear is not False]
        or [b for b in complete if b.feasible]
        or [b for b in complete if b.clear is not False]
        or complete
    )
    lowest = min(b.cost for b in feasible)
    # Ties (a wrist flip often costs exactly the same): the branch nearest the middle of
    # the joint ranges, in fractions of each range; then the first found.
    tied = [b for b in feasible if b.cost <= lowest * (1 + TIE_RTOL)]
    return min(tied, key=lambda b: (_off_centre(b.q0, lower, upper), b.index))


def _off_centre(q, lower, upper):
    finite = np.isfinite(lower) & np.isfinite(upper) & (upper > lower)
    centre = np.where(finite, 0.5 * (lower + upper), 0.0)
    half = np.where(finite, 0.5 * (upper - lower), math.pi)
    return float(np.sum(((q - centre) / half) ** 2))
