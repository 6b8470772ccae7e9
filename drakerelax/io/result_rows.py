"""trajectory.csv and via_points.json of a saved result, checked against its
(checked) summary: the CSV strictly on the declared rate's grid, every position finite;
one via-point record per via-point with a q of the trajectory's joint count."""

import math

import numpy as np

from drakerelax.io.result_fields import (
    ResultFileError,
    _all_finite,
    _bool,
    _count,
    _finite,
    _list,
    _non_negative,
    check_name,
    segments_of,
)
from drakerelax.limits import quote

#: How far (in sample periods) a time may lie from its grid point.
GRID_TOL = 1e-6


# -- trajectory.csv ----------------------------------------------------------------------
def parse_trajectory_csv(text, summary, where="trajectory.csv"):
    """trajectory.csv checked against ``summary`` (checked): ``(joint_names, t (N,),
    q (N, nq), segment list or None)``."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines:
        raise ResultFileError(f"{where}: empty (expected a header 't,<joints>' and rows)")
    header = lines[0].split(",")
    if header[0] != "t":
        raise ResultFileError(
            f"{where}: row 1: expected a header 't,<joints>', got {quote(lines[0])}"
        )
    has_segment = len(header) > 2 and header[-1] == "segment"
    names = header[1:-1] if has_segment else header[1:]
    if not names:
        raise ResultFileError(f"{where}: row 1: no joint columns")
    for i, name in enumerate(names):
        check_name(name, where, f"column {i + 2} (a joint name)")
    if len(set(names)) != len(names):
        raise ResultFileError(f"{where}: row 1: a joint name appears twice")
    rows = lines[1:]
    if len(rows) < 2:
        raise ResultFileError(f"{where}: {len(rows)} rows, at least 2 expected")
    segments = segments_of(summary)
    rate = float(summary["sample_rate_hz"])
    end = segments[-1]["start_s"] + segments[-1]["duration_s"]
    expected = sum(math.floor(s["duration_s"] * rate + 1e-9) + 2 for s in segments)
    if len(rows) > expected:
        raise ResultFileError(
            f"{where}: {len(rows):,} rows, more than the {expected:,} of {end:.6g} s at {rate:g} Hz"
        )
    width = len(header)
    for number, row in enumerate(rows, start=2):
        if row.count(",") != width - 1:
            raise ResultFileError(
                f"{where}: row {number}: {row.count(',') + 1} fields, the header has {width}"
            )
    columns = len(names) + 1
    try:
        data = np.loadtxt(rows, delimiter=",", usecols=range(columns), dtype=float,
                          comments=None, ndmin=2, encoding=None)  # fmt: skip
    except ValueError as error:
        raise ResultFileError(f"{where}: not a number: {str(error)[:200]}") from None
    bad = ~np.isfinite(data)
    if bad.any():
        row, column = (int(v) for v in np.argwhere(bad)[0])
        raise ResultFileError(
            f"{where}: row {row + 2}, column {quote(header[column])}: {data[row, column]} "
            "is not a finite number"
        )
    if np.abs(data).max() > 1e9:
        row, column = np.unravel_index(int(np.argmax(np.abs(data))), data.shape)
        raise ResultFileError(
            f"{where}: row {row + 2}, column {quote(header[column])}: {float(data[row, column])!r} "
            "is out of range (±1e9)"
        )
    segment = [row.rsplit(",", 1)[1] for row in rows] if has_segment else None
    t = data[:, 0]
    _check_grid(t, segment, segments, rate, end, where, has_segment)
    return names, t, data[:, 1:], segment


def _check_grid(t, segment, segments, rate, end, where, has_segment):
    """Each row on its segment's grid start + k / rate, k stepping by one; the last row
    at the end."""
    period = 1.0 / rate
    tol = GRID_TOL * period
    by_name = {s["name"]: s for s in segments}
    order = [s["name"] for s in segments]
    if has_segment:
        labels = segment
        unknown = [i for i, name in enumerate(labels) if name not in by_name]
        if unknown:
            raise ResultFileError(
                f"{where}: row {unknown[0] + 2}: segment {quote(labels[unknown[0]])} is not "
                f"one of summary.json's ({', '.join(order)})"
            )
        rank = np.array([order.index(name) for name in labels])
        if np.any(np.diff(rank) < 0):
            row = int(np.flatnonzero(np.diff(rank) < 0)[0]) + 3
            raise ResultFileError(f"{where}: row {row}: segments out of order")
    else:
        if len(segments) > 1:
            raise ResultFileError(
                f"{where}: no segment column, summary.json names {len(segments)} segments"
            )
        labels = None
    starts = np.array([by_name[name]["start_s"] for name in labels]) if labels else 0.0
    stops = (
        np.array([by_name[n]["start_s"] + by_name[n]["duration_s"] for n in labels])
        if labels
        else float(segments[0]["duration_s"])
    )
    local = (t - starts) * rate
    k = np.rint(local)
    on_grid = np.abs(local - k) <= GRID_TOL
    at_end = np.abs(t - stops) <= tol
    at_start = np.abs(t - starts) <= tol
    inside = (t >= starts - tol) & (t <= stops + tol)
    problem = ~inside | ~(on_grid | at_end)
    if abs(t[0]) > tol:
        problem[0] = True
    if abs(t[-1] - end) > tol:
        problem[-1] = True
    steps = np.diff(t)
    same_segment = np.array([a == b for a, b in zip(labels[:-1], labels[1:])]) if labels else True
    # Within a segment: exactly one period per row (a segment's end may come sooner).
    step_ok = np.where(
        same_segment,
        (np.abs(steps - period) <= tol) | (at_end[1:] & (steps > 0) & (steps <= period + tol)),
        (steps > 0) & (steps <= period + tol) & (at_start[1:] | at_end[:-1] | on_grid[1:]),
    )
    bad = np.flatnonzero(problem)
    bad_step = np.flatnonzero(~step_ok)
    first = min(
        int(bad[0]) if bad.size else len(t), int(bad_step[0]) + 1 if bad_step.size else len(t)
    )
    if first < len(t):
        raise ResultFileError(
            f"{where}: row {first + 2}: t = {float(t[first])!r} s is not the next point of "
            f"the grid k / {rate:g} Hz from 0 to {end:.6g} s (rows must step by one period)"
        )


# -- via_points.json ---------------------------------------------------------------------
def check_via_points(points, nq, summary, where="via_points.json"):
    """``points`` (parsed via_points.json) if every record is sound for ``nq`` joints
    and the summary's duration, else ResultFileError."""
    from drakerelax.limits import MAX_VOLUMES

    if not isinstance(points, list):
        raise ResultFileError(f"{where}: expected a JSON list of via-points")
    if not points:
        raise ResultFileError(f"{where}: no via-points")
    if len(points) > MAX_VOLUMES:
        raise ResultFileError(f"{where}: {len(points):,} via-points, more than {MAX_VOLUMES:,}")
    duration = float(summary["duration_s"])
    previous = -math.inf
    for i, point in enumerate(points):
        at = f"[{i}]"
        if not isinstance(point, dict):
            raise ResultFileError(f"{where}: {at}: expected {{index, time, q, ...}}")
        for key in ("index", "time", "q"):
            if key not in point:
                raise ResultFileError(f"{where}: {at}.{key}: missing")
        _all_finite(point, where, at)
        if _count(point["index"], where, f"{at}.index") != i:
            raise ResultFileError(f"{where}: {at}.index: {point['index']}, expected {i}")
        time_ = _non_negative(point["time"], where, f"{at}.time")
        if time_ > duration * (1 + 1e-9) + 1e-9:
            raise ResultFileError(
                f"{where}: {at}.time: {time_!r} s, after the end of the motion ({duration!r} s)"
            )
        if time_ < previous:
            raise ResultFileError(f"{where}: {at}.time: {time_!r} s, before the previous one")
        previous = time_
        for key, size in (("q", nq), ("position", 3), ("quaternion_wxyz", 4)):
            if key == "q" or key in point:
                _vector(point[key], size, where, f"{at}.{key}")
        if "inside" in point:
            _bool(point["inside"], where, f"{at}.inside")
    return points


def _vector(value, size, where, key):
    values = _list(value, where, key)
    if len(values) != size:
        raise ResultFileError(f"{where}: {key}: {len(values)} values, expected {size}")
    for i, item in enumerate(values):
        v = _finite(item, where, f"{key}[{i}]")
        if abs(v) > 1e9:
            raise ResultFileError(f"{where}: {key}[{i}]: {v!r} is out of range (±1e9)")
    return values
