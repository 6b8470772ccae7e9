"""What :func:`~drakerelax.testing.checks.check_result` verified, one line each, and
the speed envelope re-derived from trajectory.csv.

The shortest traversal of a path within the joint limits (toppra) is a property of the
path's geometry, not of its timing: the saved rows, splined over their own time
(normalised to [0, 1]), are that path, so toppra on them must find summary.json's
``min_duration_s`` again.
"""

import numpy as np
from scipy.interpolate import CubicSpline

from drakerelax.check.envelope import speed_envelope
from drakerelax.errors import DrakeRelaxError
from drakerelax.testing.report import Finding

#: Relative tolerance of the re-derived shortest traversal (the rows' spline against the
#: builder's path: 0.07 % on case A, 0.3 % on the test suite's small arc).
ENVELOPE_RTOL = 0.02


def envelope_check(robot, t, q, summary):
    """``(line, finding or None)``: toppra's shortest traversal of the motion's rows
    ``t`` (N,), ``q`` (N, nq) against summary.json's ``min_duration_s``."""
    reported = summary.get("min_duration_s")
    velocity = np.asarray(robot.velocity_limits, float)
    acceleration = np.asarray(
        np.full(velocity.shape, np.inf)
        if robot.acceleration_limits is None
        else robot.acceleration_limits,
        float,
    )
    if not (np.isfinite(velocity).any() or np.isfinite(acceleration).any()):
        return "envelope: not re-derived (no finite joint limit)", None
    if reported is None:
        return "envelope: not re-derived (summary.json has no min_duration_s)", None
    spline = CubicSpline((t - t[0]) / (t[-1] - t[0]), q, axis=0, bc_type="clamped")
    try:
        envelope = speed_envelope(lambda s, order=0: spline(s, order), velocity, acceleration)
    except DrakeRelaxError as error:
        return f"envelope: not re-derived ({error})", None
    found, reported = float(envelope.min_duration_s), float(reported)
    line = (
        f"envelope: shortest traversal {found:.4g} s by toppra on trajectory.csv's path "
        f"(summary.json: {reported:.4g} s)"
    )
    if abs(found - reported) <= ENVELOPE_RTOL * reported:
        return line, None
    message = (
        f"min_duration_s re-derived from trajectory.csv: {found:.4g} s, summary.json "
        f"reports {reported:.4g} s (tolerance {100 * ENVELOPE_RTOL:g} %)"
    )
    return line, Finding("envelope", message, value=found, limit=reported)


def verified_lines(robot, t, via, cost_name, cost, reported, units, clearance):
    """One line per thing :func:`check_result` re-derived, for ``str(report)``."""
    inside = sum(v.inside for v in via)
    bounds = ["position"] + [
        name
        for name, limits in (
            ("velocity", robot.velocity_limits),
            ("acceleration", robot.acceleration_limits),
        )
        if limits is not None and np.isfinite(limits).any()
    ]
    lines = [
        f"membership: {inside} of {len(via)} via-points inside their volumes "
        "(forward kinematics of the saved q)",
        f"limits: {', '.join(bounds)} on {len(t)} rows of trajectory.csv "
        "(finite differences of the saved positions)",
    ]
    if cost is not None:
        lines.append(
            f"cost: {cost_name} {cost:.6g} {units} by finite differences "
            f"(summary.json: {reported:.6g})"
        )
    if clearance is not None:
        lines.append(f"clearance: {clearance} (Drake's signed distances on every row)")
    return lines
