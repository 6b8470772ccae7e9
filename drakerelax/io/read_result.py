"""Result folders as input: the one validating reader of ``summary.json``,
``trajectory.csv`` and ``via_points.json`` (``drakerelax check``, the pytest plugin,
``export``, ``batch``'s summary).

A result folder may have been edited, truncated, mixed with another run's files or
written by an attacker, so nothing in it is trusted:

* every file's size is checked before it is read (:data:`MAX_JSON_BYTES`,
  :data:`MAX_CSV_BYTES`), JSON is strict (no NaN/Infinity literals, no duplicate keys,
  nesting bounded), text is UTF-8;
* every field drakerelax reads has its type, range and finiteness checked; a number
  anywhere in summary.json must be finite;
* trajectory.csv's time column starts at 0 and steps by exactly one period of the
  declared ``sample_rate_hz`` within each segment (the end of a segment may be off the
  grid), so no row is missing, repeated or moved; every position is finite;
* via_points.json holds one record per via-point, each with a q of the trajectory's
  joint count, inside the duration;
* the three files are one set: the writer (:func:`drakerelax.io.outputs.result_files`)
  seals summary.json with a set id and the SHA-256 of the other two; a reader that sees
  a mismatch while the folder is being rewritten reads again (a torn read), and reports
  the mismatch when it stays.

Every defect is a :class:`ResultFileError` (a one-line ``DrakeRelaxError``) that names
the file and the field.
"""

import hashlib
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from drakerelax.errors import DrakeRelaxError
from drakerelax.limits import MAX_SAMPLES, quote

#: summary.json and via_points.json larger than this are refused unread (bytes).
MAX_JSON_BYTES = 16 * 1024 * 1024
#: trajectory.csv larger than this is refused unread (bytes): 10⁶ rows of 6 joints at
#: 17 digits are about 130 MB, the sample limit's worth.
MAX_CSV_BYTES = 160 * 1024 * 1024
#: Nesting depth of a JSON value (summary.json needs 4).
MAX_JSON_DEPTH = 32
#: Length of a name (scenario, joint, segment, cost) read from a result.
MAX_NAME = 200
#: Sample rates above this (Hz) are refused (no controller runs faster).
MAX_RATE_HZ = 1e6
#: How far (in sample periods) a time may lie from its grid point.
GRID_TOL = 1e-6
#: How often a reader re-reads a set that is being rewritten, and how long it waits.
READ_ATTEMPTS = 20
READ_PAUSE_S = 0.05
#: The key of summary.json that seals the set (:func:`seal`).
SET_KEY = "set"
FILES = ("summary.json", "trajectory.csv", "via_points.json")


class ResultFileError(DrakeRelaxError):
    """A result file that is missing, malformed or inconsistent (names file and field)."""


class _TornRead(ResultFileError):
    """The files are of two sets (or the folder is mid-commit): worth reading again."""


@dataclass
class SavedResult:
    """A validated result folder.

    Attributes
    ----------
    folder : Path or None
    summary : dict
        summary.json, validated (see :func:`check_summary`).
    joint_names : list of str
    t : ndarray, shape (N,)
    q : ndarray, shape (N, nq)
    segment : list of str or None
        The ``segment`` column of a robot program.
    via_points : list of dict or None
        via_points.json, validated (None when not read).
    mismatch : str or None
        Why the files are not the set summary.json was sealed with (see
        :func:`read_result`).
    """

    folder: Optional[Path]
    summary: dict
    joint_names: list
    t: np.ndarray
    q: np.ndarray
    segment: Optional[list]
    via_points: Optional[list]
    mismatch: Optional[str] = None  #: why the files are not one sealed set, or None

    @property
    def segments(self):
        """``{name, start_s, duration_s}`` each (one ``motion`` without a program)."""
        return segments_of(self.summary)


def seal(summary, texts):
    """``summary`` with the set it belongs to: a fresh id and the SHA-256 of each other
    file of ``texts`` (file name → text)."""
    import uuid

    digests = {name: _sha256(text.encode()) for name, text in sorted(texts.items())}
    return {**summary, SET_KEY: {"id": uuid.uuid4().hex, "sha256": digests}}


def _sha256(data):
    return hashlib.sha256(data).hexdigest()


# -- reading a folder --------------------------------------------------------------------
def read_result(folder, via_points=True, mismatch="error"):
    """Read and validate the result in ``folder``: :class:`SavedResult`.

    A read is a snapshot: the files' identities (inode, size, mtime) are the same before
    and after it and no commit journal is there, else it is read again (a writer was
    renaming a new set in). Files that stay of two sets -- mixed or edited by hand --
    are an error, or with ``mismatch="report"`` the result's ``mismatch`` line.

    Raises
    ------
    ResultFileError
    """
    folder = Path(folder)
    names = FILES if via_points else FILES[:2]
    for attempt in range(READ_ATTEMPTS):
        try:
            saved = _read_once(folder, names)
        except _TornRead:
            if attempt == READ_ATTEMPTS - 1:
                raise
            time.sleep(READ_PAUSE_S)
            continue
        if saved.mismatch and mismatch == "error":
            raise ResultFileError(saved.mismatch)
        return saved


def read_summary(folder):
    """summary.json of ``folder`` alone, validated (for a batch's table)."""
    path = Path(folder) / "summary.json"
    return check_summary(parse_json(_read_bytes(path, MAX_JSON_BYTES), path), path)


def _identities(folder, names):
    import os

    out = []
    for name in names:
        try:
            info = os.stat(folder / name)
            out.append((info.st_ino, info.st_size, info.st_mtime_ns))
        except OSError:
            out.append(None)
    return out


def _read_once(folder, names):
    from drakerelax.io.files import JOURNAL

    names = sorted(names, key=_order)  # trajectory.csv first: its absence says the most
    before = _identities(folder, names)
    if (folder / JOURNAL).exists():
        raise _TornRead(
            f"{folder}: a set of result files is being committed there (or its commit was "
            f"interrupted: {JOURNAL}; the next drakerelax write into the folder completes it)"
        )
    data = {name: _read_bytes(folder / name, _limit(name)) for name in names}
    if _identities(folder, names) != before or (folder / JOURNAL).exists():
        raise _TornRead(f"{folder}: the result files changed while they were read")
    where = folder / "summary.json"
    summary = check_summary(parse_json(data["summary.json"], where), where)
    mismatch = _set_mismatch(folder, summary, data)
    names_, t, q, segment = parse_trajectory_csv(
        _text(data["trajectory.csv"], folder / "trajectory.csv"),
        summary,
        folder / "trajectory.csv",
    )
    points = None
    if "via_points.json" in data:
        where = folder / "via_points.json"
        points = check_via_points(
            parse_json(data["via_points.json"], where), len(names_), summary, where
        )
    return SavedResult(folder, summary, names_, t, q, segment, points, mismatch)


def _order(name):
    return ("trajectory.csv", "via_points.json", "summary.json").index(name)


def _limit(name):
    return MAX_CSV_BYTES if name.endswith(".csv") else MAX_JSON_BYTES


def _read_bytes(path, limit):
    """The bytes of a regular file of at most ``limit`` bytes (checked before reading)."""
    import os
    import stat

    try:
        handle = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise ResultFileError(
            f"{path}: not found (write it with result.save(DIR) or optimize --out DIR)"
        ) from None
    except OSError as error:
        raise ResultFileError(f"{path}: cannot be read: {error.strerror}") from None
    try:
        info = os.fstat(handle)
        if not stat.S_ISREG(info.st_mode):
            raise ResultFileError(f"{path}: not a regular file")
        if info.st_size > limit:
            raise ResultFileError(
                f"{path}: {info.st_size:,} bytes, more than the {limit:,} allowed"
            )
        with os.fdopen(os.dup(handle), "rb") as stream:
            data = stream.read(limit + 1)
    except OSError as error:
        raise ResultFileError(f"{path}: cannot be read: {error.strerror}") from None
    finally:
        os.close(handle)
    if len(data) > limit:  # grew while it was read
        raise ResultFileError(f"{path}: more than the {limit:,} bytes allowed")
    return data


def _set_mismatch(folder, summary, data):
    """None when the files are the ones summary.json was sealed with (or it was not
    sealed: written before results were), else the line that says which is not."""
    sealed = summary.get(SET_KEY)
    if sealed is None:
        return None
    for name, digest in sealed["sha256"].items():
        if name in data and _sha256(data[name]) != digest:
            return (
                f"{folder / name}: not the file summary.json was written with (set "
                f"{sealed['id']}): it comes from another run, or it was changed"
            )
    return None


# -- JSON --------------------------------------------------------------------------------
def parse_json(data, where):
    """Strict JSON of ``data`` (bytes): UTF-8, no NaN/Infinity, no duplicate keys,
    bounded nesting."""
    text = _text(data, where)

    def constant(name):
        raise ResultFileError(f"{where}: {name} is not JSON (a non-finite number)")

    def pairs(items):
        out = {}
        for key, value in items:
            if key in out:
                raise ResultFileError(f"{where}: duplicate key {quote(key)}")
            out[key] = value
        return out

    try:
        value = json.loads(text, parse_constant=constant, object_pairs_hook=pairs)
    except ResultFileError:
        raise
    except RecursionError:
        raise ResultFileError(f"{where}: nested more than {MAX_JSON_DEPTH} deep") from None
    except ValueError as error:
        raise ResultFileError(f"{where}: not valid JSON: {error}") from None
    if _depth(value) > MAX_JSON_DEPTH:
        raise ResultFileError(f"{where}: nested more than {MAX_JSON_DEPTH} deep")
    return value


def _depth(value):
    """The nesting depth of a parsed JSON value (iteratively: no recursion to exhaust)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, (dict, list)):
            deepest = max(deepest, depth)
            if depth <= MAX_JSON_DEPTH:
                children = item.values() if isinstance(item, dict) else item
                stack.extend((child, depth + 1) for child in children)
    return deepest


def _text(data, where):
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ResultFileError(f"{where}: not UTF-8 text (byte {error.start})") from None


# -- fields ------------------------------------------------------------------------------
def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _finite(value, where, key):
    if not _is_number(value):
        raise ResultFileError(f"{where}: {key}: expected a number, got {quote(value)}")
    value = float(value) if abs(value) < 1e300 else math.inf
    if not math.isfinite(value):
        raise ResultFileError(f"{where}: {key}: must be a finite number, got {value}")
    return value


def _positive(value, where, key):
    value = _finite(value, where, key)
    if not value > 0:
        raise ResultFileError(f"{where}: {key}: must be positive, got {value!r}")
    return value


def _non_negative(value, where, key):
    value = _finite(value, where, key)
    if not value >= 0:
        raise ResultFileError(f"{where}: {key}: must be non-negative, got {value!r}")
    return value


def _count(value, where, key):
    if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value <= 2**53:
        raise ResultFileError(
            f"{where}: {key}: expected a count (an integer ≥ 0), got {quote(value)}"
        )
    return value


def check_name(value, where, key):
    """A name: a non-empty string of printable characters, no line break, bounded."""
    if not isinstance(value, str) or not value:
        raise ResultFileError(f"{where}: {key}: expected a non-empty name, got {quote(value)}")
    if len(value) > MAX_NAME:
        raise ResultFileError(f"{where}: {key}: longer than {MAX_NAME} characters")
    if not value.isprintable():
        raise ResultFileError(
            f"{where}: {key}: {quote(value)} holds a line break or a control character"
        )
    return value


def _bool(value, where, key):
    if not isinstance(value, bool):
        raise ResultFileError(f"{where}: {key}: expected true or false, got {quote(value)}")
    return value


def _list(value, where, key):
    if not isinstance(value, list):
        raise ResultFileError(f"{where}: {key}: expected a list, got {quote(value)}")
    return value


def _nullable(check):
    def checked(value, where, key):
        return None if value is None else check(value, where, key)

    return checked


def _numbers_or_null(value, where, key):
    for i, item in enumerate(_list(value, where, key)):
        if item is not None:
            _finite(item, where, f"{key}[{i}]")
    return value


def _cost_name(value, where, key):
    from drakerelax.evaluation.costs import COSTS

    check_name(value, where, key)
    if value not in COSTS:
        raise ResultFileError(
            f"{where}: {key}: unknown cost {quote(value)} (known: {', '.join(COSTS)})"
        )
    return value


def _stop(value, where, key):
    from drakerelax.errors import StopReason

    known = [s.value for s in StopReason]
    if value not in known:
        raise ResultFileError(f"{where}: {key}: {quote(value)} is not one of {', '.join(known)}")
    return value


def _strings(value, where, key):
    for i, item in enumerate(_list(value, where, key)):
        if not isinstance(item, str):
            raise ResultFileError(f"{where}: {key}[{i}]: expected a string")
    return value


def _violations(value, where, key):
    for i, item in enumerate(_list(value, where, key)):
        if not isinstance(item, dict) or not isinstance(item.get("kind"), str):
            raise ResultFileError(f"{where}: {key}[{i}]: expected {{kind, joint, time, ...}}")
    return value


def _segments(value, where, key):
    if not _list(value, where, key):
        raise ResultFileError(f"{where}: {key}: empty")
    end, seen = 0.0, set()
    for i, item in enumerate(value):
        at = f"{key}[{i}]"
        if not isinstance(item, dict):
            raise ResultFileError(f"{where}: {at}: expected {{name, start_s, duration_s}}")
        name = check_name(item.get("name"), where, f"{at}.name")
        if name in seen:
            raise ResultFileError(f"{where}: {at}.name: {quote(name)} appears twice")
        seen.add(name)
        start = _non_negative(item.get("start_s"), where, f"{at}.start_s")
        duration = _positive(item.get("duration_s"), where, f"{at}.duration_s")
        if abs(start - end) > 1e-9 * max(1.0, end):
            raise ResultFileError(
                f"{where}: {at}.start_s: {start!r} s, the previous segment ends at {end!r} s"
            )
        end = start + duration
    if "motion" not in seen:
        raise ResultFileError(f"{where}: {key}: no segment named 'motion'")
    return value


#: summary.json: key → check, for every key drakerelax reads or documents.
SUMMARY_FIELDS = {
    "scenario": check_name,
    "method": check_name,
    "cost_name": _cost_name,
    "units": check_name,
    "initial_cost": _nullable(_non_negative),
    "cost": _non_negative,
    "iterations": _count,
    "evaluations": _count,
    "ik_solves": _count,
    "wall_time_s": _non_negative,
    "history": _numbers_or_null,
    "duration_s": _positive,
    "sample_rate_hz": _positive,
    "feasible": _bool,
    "violations": _violations,
    "reduction": _nullable(_non_negative),
    "stopped_by": _stop,
    "notes": _strings,
    "segments": _segments,
    "motion_law_history": _numbers_or_null,
    "motion_law_nodes": _numbers_or_null,
    "min_duration_s": _nullable(_non_negative),
}
#: The keys a result folder's summary.json must have (a test's in-memory one may lack
#: all but the first two).
REQUIRED = ("sample_rate_hz", "duration_s", "scenario", "cost_name", "units", "cost", "feasible")


def check_summary(summary, where, required=REQUIRED):
    """``summary`` (parsed summary.json) if every field is sound, else ResultFileError."""
    if not isinstance(summary, dict):
        raise ResultFileError(f"{where}: expected a JSON object, got {type(summary).__name__}")
    for key in required:
        if key not in summary:
            raise ResultFileError(f"{where}: {key}: missing")
    _all_finite(summary, where, "")
    for key, check in SUMMARY_FIELDS.items():
        if key in summary:
            check(summary[key], where, key)
    if "cost_name" in summary and "units" in summary:
        from drakerelax.evaluation.costs import COSTS

        units = COSTS[summary["cost_name"]][1]
        if summary["units"] != units:
            raise ResultFileError(
                f"{where}: units: {quote(summary['units'])}, the units of "
                f"{summary['cost_name']} are {units}"
            )
    rate, duration = summary["sample_rate_hz"], summary["duration_s"]
    if rate > MAX_RATE_HZ:
        raise ResultFileError(f"{where}: sample_rate_hz: {rate!r} Hz, more than {MAX_RATE_HZ:g}")
    total = segments_of(summary)[-1]
    total = total["start_s"] + total["duration_s"]
    if total * rate > MAX_SAMPLES:
        raise ResultFileError(
            f"{where}: duration × sample_rate_hz = {total * rate:.3g} samples, more than "
            f"{MAX_SAMPLES:,}"
        )
    motion = next(s for s in segments_of(summary) if s["name"] == "motion")
    if abs(motion["duration_s"] - duration) > 1e-9 * max(1.0, duration):
        raise ResultFileError(
            f"{where}: segments: the motion lasts {motion['duration_s']!r} s, "
            f"duration_s is {duration!r}"
        )
    if SET_KEY in summary:
        _check_seal(summary[SET_KEY], where)
    return summary


def _check_seal(sealed, where):
    ok = (
        isinstance(sealed, dict)
        and isinstance(sealed.get("id"), str)
        and isinstance(sealed.get("sha256"), dict)
        and set(sealed["sha256"]) <= set(FILES[1:])
        and all(isinstance(d, str) and len(d) == 64 for d in sealed["sha256"].values())
    )
    if not ok:
        raise ResultFileError(f"{where}: {SET_KEY}: expected {{id, sha256: {{file: digest}}}}")


def _all_finite(value, where, key):
    if isinstance(value, dict):
        for k, item in value.items():
            _all_finite(item, where, f"{key}.{k}" if key else str(k))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _all_finite(item, where, f"{key}[{i}]")
    elif isinstance(value, float) and not math.isfinite(value):
        raise ResultFileError(f"{where}: {key}: must be a finite number, got {value}")


def segments_of(summary):
    """The segments of a (checked) summary: its ``segments``, or the motion alone."""
    return summary.get("segments") or [
        {"name": "motion", "start_s": 0.0, "duration_s": float(summary["duration_s"])}
    ]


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
            f"{where}: row {row + 2}, column {quote(header[column])}: {data[row, column]!r} "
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
            f"{where}: row {first + 2}: t = {t[first]!r} s is not the next point of the grid "
            f"k / {rate:g} Hz from 0 to {end:.6g} s (rows must step by one period)"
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
