"""Checks that re-derive a saved result from its files and the robot model, for the
user's own pytest suite (and ``drakerelax check SCENARIO OUT_DIR``).

:func:`check_result` trusts nothing the optimiser reported. It reads ``summary.json``,
``trajectory.csv`` and ``via_points.json`` (the README's *Outputs*) and re-derives:

* each via-point inside its volume, by forward kinematics of the saved q (the plant's);
* the joint position limits on every row of trajectory.csv, and the velocity and
  acceleration limits from finite differences of those rows (central first and second
  differences: each is a weighted mean of the true derivative over ±1 sample period, so
  it never exceeds the trajectory's own bound; :data:`LIMIT_RTOL` absorbs round-off);
* the cost (``max_joint_jerk`` by third differences, ``rms_joint_jerk``,
  ``max_joint_acceleration`` by second differences) against the reported one, to within
  :data:`COST_RTOL`, on the motion's rows only (never across an approach or retract
  junction, where the acceleration jumps);
* that the saved via configurations lie on the trajectory at their times, and that the
  time column is the grid k / sample_rate_hz;
* the clearance to obstacles when the scenario has an ``environment`` (through
  :func:`clearance_hook`; skipped with a note otherwise).

The ``assert_*`` methods of the returned :class:`CheckReport` raise ``AssertionError``
with one line per problem naming the joint, time, value and limit. The pytest plugin
(:mod:`drakerelax.testing.plugin`, registered through the ``pytest11`` entry point) gives
the fixture ``drakerelax_check``, which is :func:`check_result`.

This module is layer 5: it may import everything, and changes nothing.
"""

import csv
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from drakerelax.check.clearance import TOL_M as CLEARANCE_TOL_M
from drakerelax.check.limits import check_limits, unchecked_bounds, unchecked_note
from drakerelax.errors import DrakeRelaxError
from drakerelax.evaluation.costs import COSTS
from drakerelax.io.read_result import check_cost_name, read_result
from drakerelax.testing.rederived import envelope_check, verified_lines
from drakerelax.testing.report import CheckReport, Clearance, Finding, ViaPointCheck

#: Relative slack on the velocity and acceleration limits for the finite differences.
LIMIT_RTOL = 1e-3
#: Relative tolerance of the re-derived cost against the reported one.
COST_RTOL = 0.02
#: How far (rad, m) a saved via configuration may lie from the trajectory at its time.
VIA_Q_TOL = 1e-4
#: How far (in sample periods) a time in trajectory.csv may lie from the grid k / rate.
GRID_TOL = 1e-6
#: Extra slack (1 + this) on the position limits: the CSV has 17 significant digits.
_POSITION_SLACK = 1e-9

_FILES = ("summary.json", "trajectory.csv", "via_points.json")


def _load_scenario(scenario):
    if isinstance(scenario, (str, Path)):
        from drakerelax.scenario import load_scenario

        return load_scenario(scenario)
    return scenario


def read_trajectory_csv(path):
    """trajectory.csv as ``(joint_names, t (N,), q (N, nq), segment list or None)``."""
    with open(path, newline="") as stream:
        rows = list(csv.reader(stream))
    if not rows or rows[0][:1] != ["t"]:
        raise AssertionError(f"{path}: not a drakerelax trajectory.csv (header 't,<joints>')")
    header = rows[0]
    has_segment = header[-1] == "segment"
    names = header[1:-1] if has_segment else header[1:]
    width = len(header)
    for number, row in enumerate(rows[1:], start=2):
        if len(row) != width:
            raise AssertionError(f"{path}:{number}: {len(row)} fields, the header has {width}")
    try:
        data = np.array([row[: len(names) + 1] for row in rows[1:]], dtype=float)
    except ValueError as error:
        raise AssertionError(f"{path}: not a number: {error}") from None
    segment = [row[-1] for row in rows[1:]] if has_segment else None
    return names, data[:, 0], data[:, 1:], segment


def _first_differences(t, q):
    return np.gradient(q, t, axis=0, edge_order=2)


def _second_differences(t, q):
    """Central second differences on a (possibly non-uniform) grid; ends copied."""
    h1 = (t[1:-1] - t[:-2])[:, None]
    h2 = (t[2:] - t[1:-1])[:, None]
    inner = 2.0 * ((q[2:] - q[1:-1]) / h2 - (q[1:-1] - q[:-2]) / h1) / (h1 + h2)
    return np.vstack([inner[:1], inner, inner[-1:]])


def _third_differences(t, q, rate):
    """Third differences on the runs of uniform spacing 1/rate: (times (M,), values (M, nq))."""
    h = 1.0 / rate
    uniform = np.abs(np.diff(t) - h) <= GRID_TOL * h
    ok = uniform[:-2] & uniform[1:-1] & uniform[2:]
    d3 = np.diff(q, 3, axis=0)[ok] / h**3
    centre = (t[1:-2] + 0.5 * h)[ok]
    return centre, d3


def rederive_cost(cost_name, t, q, rate):
    """The cost from positions on the grid by finite differences: ``(value, (joint_index,
    time) or None)``; ``(None, None)`` for a cost that has no finite-difference form."""
    if cost_name in ("max_joint_jerk", "rms_joint_jerk"):
        times, values = _third_differences(t, q, rate)
    elif cost_name == "max_joint_acceleration":
        times, values = t[1:-1], _second_differences(t, q)[1:-1]
    else:
        return None, None
    if values.size == 0:
        return None, None
    if cost_name == "rms_joint_jerk":
        return float(np.sqrt(np.mean(values**2))), None
    k, j = np.unravel_index(int(np.argmax(np.abs(values))), values.shape)
    return float(abs(values[k, j])), (int(j), float(times[k]))


def clearance_hook(scenario, t, q):
    """The clearance of the robot along ``q`` (N, nq) at times ``t``, or a note.

    Returns ``(Clearance or None, note or None)``. The scenario's obstacles
    (``environment``, DESIGN.md *Obstacles and clearance*) and, with
    ``clearance.self_collision``, the robot against itself are checked by
    ``drakerelax.check.clearance.clearance_on_grid(scenario, t, q)`` when that exists,
    returning ``(distance_m, pair, time_s, margin_m)`` of the pair nearest its own
    margin; with neither, or before that module exists, the check is skipped and the
    note says so.
    """
    spec = getattr(scenario, "spec", None)
    environment = getattr(scenario, "environment", None) or getattr(spec, "environment", None)
    settings = getattr(scenario, "clearance", None) or getattr(spec, "clearance", None)
    if not environment and not getattr(settings, "self_collision", False):
        return None, "clearance: not checked (the scenario has no environment)"
    try:
        from drakerelax.check.clearance import clearance_on_grid
    except ImportError:
        return None, "clearance: not checked (no clearance check in this drakerelax version)"
    distance, pair, time_s, required, self_pair = clearance_on_grid(scenario, t, q)
    return Clearance(float(distance), str(pair), float(time_s), float(required), self_pair), None


def _limit_findings(report_t, q, qd, qdd, robot, names):
    """Joint limits on the grid, with the analytic checker's run-by-run reporting."""

    class _Grid:  # the fields check_limits reads
        pass

    grid = _Grid()
    grid.t, grid.q, grid.qd, grid.qdd, grid.joint_names = report_t, q, qd, qdd, names
    kept = []
    for v in check_limits(grid, robot).violations:
        rtol = _POSITION_SLACK if v.kind == "position" else LIMIT_RTOL
        if abs(v.value - v.limit) > rtol * max(1.0, abs(v.limit)):
            kept.append(v)
    return kept


def _violation_finding(v):
    unit = {"position": "rad", "velocity": "rad/s", "acceleration": "rad/s^2"}[v.kind]
    how = {"position": "", "velocity": " (first differences)", "acceleration": " (second d.)"}
    return Finding(
        v.kind,
        f"{v.kind} of {v.joint} at t = {v.time:.3f} s: {v.value:.6g} {unit} beyond limit "
        f"{v.limit:.6g} {unit}{how[v.kind]}",
        v.joint,
        v.time,
        v.value,
        v.limit,
    )


def _relative(value, reference):
    return f"{100 * (value / reference - 1):+.1f} %" if reference else "reported as 0"


def _outside_band(volume, q):
    """Words when a redundant arm's joint (robot.redundancy) left its band, or ""."""
    offset = q[volume.joint_index] - volume.centre
    if volume.lower[-1] - 1e-9 <= offset <= volume.upper[-1] + 1e-9:
        return ""
    return (
        f"{volume.joint_name} is {offset:+.6g} rad from the seed chain's "
        f"{volume.centre:.6g} rad, beyond its band [{volume.lower[-1]:.6g}, "
        f"{volume.upper[-1]:.6g}] (robot.redundancy)"
    )


def check_result(scenario, out_dir, require=None):
    """Re-derive a saved result from its files and the robot model.

    Parameters
    ----------
    scenario : Scenario, str or Path
        The scenario the result was planned for (a path or bundled name is loaded).
    out_dir : str or Path
        The folder with summary.json, trajectory.csv and via_points.json.
    require : sequence of str, optional
        Joint bounds (``position``, ``velocity``, ``acceleration``) that must be checked,
        besides the scenario's ``feasibility.require``: one that no joint of the model
        has is a finding (kind ``unchecked``); any other is a note.

    Returns
    -------
    CheckReport
        Its ``findings`` list every problem; ``assert_feasible()``, ``assert_inside()``,
        ``assert_cost_at_most(value)`` and ``assert_clearance()`` raise on them.

    Raises
    ------
    AssertionError
        When a file is missing or unreadable.
    """
    scenario = _load_scenario(scenario)
    out_dir = Path(out_dir)
    try:
        saved = read_result(out_dir, mismatch="report")
        check_cost_name(saved.summary, out_dir / "summary.json", COSTS)
    except DrakeRelaxError as error:
        raise AssertionError(str(error)) from None
    summary, points = saved.summary, saved.via_points
    names, t, q, segment = saved.joint_names, saved.t, saved.q, saved.segment
    robot = scenario.robot
    findings = [Finding("file", saved.mismatch)] if saved.mismatch else []
    notes = []
    if names != list(robot.joint_names):
        raise AssertionError(
            f"{out_dir / 'trajectory.csv'}: joints {', '.join(names)} are not the model's "
            f"({', '.join(robot.joint_names)})"
        )
    rate = float(summary["sample_rate_hz"])

    # The time column: strictly increasing, on the grid k / rate (the last row may be T).
    k = np.rint(t * rate)
    off = np.abs(t * rate - k) > GRID_TOL
    off[-1] = False
    if np.any(np.diff(t) <= 0) or np.any(off):
        row = int(np.flatnonzero(off)[0]) if np.any(off) else int(np.argmin(np.diff(t)))
        findings.append(
            Finding(
                "file",
                f"trajectory.csv row {row + 2}: t = {t[row]!r} s is not on the grid "
                f"k / {rate:g} Hz or not increasing",
                time=float(t[row]),
            )
        )

    # Limits by finite differences of the saved positions.
    qd = _first_differences(t, q)
    qdd = _second_differences(t, q)
    violations = _limit_findings(t, q, qd, qdd, robot, names)
    findings += [_violation_finding(v) for v in violations]

    # The motion's rows (a robot program also has approach and retract).
    motion_start, motion_end = 0.0, float(summary["duration_s"])
    for s in summary.get("segments") or []:
        if s["name"] == "motion":
            motion_start, motion_end = float(s["start_s"]), float(s["start_s"] + s["duration_s"])
    eps = GRID_TOL / rate
    rows = (t >= motion_start - eps) & (t <= motion_end + eps)
    if segment is None and abs(t[-1] - motion_end) > eps:
        findings.append(
            Finding(
                "file",
                f"trajectory.csv ends at t = {t[-1]:.6g} s, the duration is {motion_end:.6g} s",
            )
        )

    # Via-points: forward kinematics of the saved q, and the trajectory through them.
    via = []
    if len(points) != len(scenario.volumes):
        findings.append(
            Finding(
                "via_point",
                f"via_points.json has {len(points)} via-points, the scenario "
                f"{len(scenario.volumes)} volumes",
            )
        )
    spline = CubicSpline(t[rows], q[rows], axis=0) if np.count_nonzero(rows) > 3 else None
    for volume, point in zip(scenario.volumes, points):
        q_i = np.asarray(point["q"], float)
        time = motion_start + float(point["time"])
        why = volume.why_outside(robot.tool_pose(q_i))
        if not why and not robot.within_position_limits(q_i, tol=1e-9):
            why = "its q is outside the joint position limits"
        if not why and getattr(volume, "joint_index", None) is not None:
            why = _outside_band(volume, q_i)
        via.append(ViaPointCheck(int(point["index"]), time, q_i, not why, why))
        if why:
            findings.append(
                Finding(
                    "via_point",
                    f"via-point {point['index']} at t = {time:.3f} s: outside its "
                    f"{volume.kind} by forward kinematics of its q: {why}",
                    time=time,
                )
            )
        if spline is not None:
            gap = np.abs(spline(time) - q_i)
            j = int(np.argmax(gap))
            if gap[j] > VIA_Q_TOL:
                findings.append(
                    Finding(
                        "trajectory",
                        f"via-point {point['index']}: trajectory.csv has {names[j]} = "
                        f"{float(spline(time)[j]):.6g} rad at t = {time:.3f} s, "
                        f"via_points.json {q_i[j]:.6g} rad ({gap[j]:.3g} rad apart, "
                        f"limit {VIA_Q_TOL:g})",
                        names[j],
                        time,
                        float(spline(time)[j]),
                        float(q_i[j]),
                    )
                )

    # The cost, by finite differences on the motion's rows.
    cost_name = summary.get("cost_name", scenario.cost_name)
    units = summary.get("units", "")
    reported = float(summary["cost"])
    cost, at = rederive_cost(cost_name, t[rows], q[rows], rate)
    cost_at = None
    if cost is None:
        notes.append(f"cost: '{cost_name}' has no finite-difference form; not re-derived")
    else:
        cost_at = (names[at[0]], at[1]) if at else None
        if abs(cost - reported) > COST_RTOL * max(abs(reported), 1e-12):
            where = f" ({cost_at[0]} at t = {cost_at[1]:.3f} s)" if cost_at else ""
            findings.append(
                Finding(
                    "cost",
                    f"{cost_name} re-derived from trajectory.csv: {cost:.6g} {units}{where}, "
                    f"summary.json reports {reported:.6g} ({_relative(cost, reported)}, "
                    f"tolerance {100 * COST_RTOL:g} %)",
                    cost_at[0] if cost_at else None,
                    cost_at[1] if cost_at else None,
                    cost,
                    reported,
                )
            )

    clearance, note = clearance_hook(scenario, t, q)
    if note:
        notes.append(note)
    if clearance is not None and clearance.min_distance_m < clearance.required_m - CLEARANCE_TOL_M:
        findings.append(
            Finding(
                "collision",
                f"clearance of {clearance.pair} at t = {clearance.time_s:.3f} s: "
                f"{clearance.min_distance_m:.6g} m below limit {clearance.required_m:.6g} m",
                clearance.pair,
                clearance.time_s,
                clearance.min_distance_m,
                clearance.required_m,
            )
        )
    if summary.get("feasible") is True and violations:
        notes.append("summary.json says feasible, the re-derived limits do not")
    unchecked = unchecked_bounds(robot)  # from the model, not from summary.json
    required = set(getattr(scenario, "require", None) or []) | set(require or [])
    for kind in unchecked:
        note = unchecked_note(kind)
        notes.append(note)
        if kind in required:
            findings.append(Finding("unchecked", f"{note}; required", kind))
    if "unchecked" in summary and sorted(summary["unchecked"]) != sorted(unchecked):
        notes.append(f"summary.json says unchecked {summary['unchecked']}, the model {unchecked}")
    envelope_line, envelope_finding = envelope_check(robot, t[rows], q[rows], summary)
    if envelope_finding is not None:
        findings.append(envelope_finding)
    verified = verified_lines(robot, t, via, cost_name, cost, reported, units, clearance)
    verified.append(envelope_line)
    return CheckReport(
        scenario_name=summary.get("scenario", scenario.name),
        out_dir=out_dir,
        joint_names=names,
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        segment=segment,
        via_points=via,
        limit_violations=violations,
        cost_name=cost_name,
        units=units,
        reported_cost=reported,
        cost=cost,
        cost_at=cost_at,
        clearance=clearance,
        findings=findings,
        notes=notes,
        verified=verified,
        unchecked=unchecked,
    )
