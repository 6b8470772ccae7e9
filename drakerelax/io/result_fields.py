"""The fields of a saved result, checked: strict JSON (UTF-8, no NaN/Infinity, no
duplicate keys, bounded nesting) and every field of ``summary.json`` drakerelax reads,
typed, finite and in range (:func:`check_summary`). Used by
:mod:`drakerelax.io.read_result`, which reads the folder."""

import json
import math

from drakerelax.errors import DrakeRelaxError, StopReason
from drakerelax.limits import MAX_SAMPLES, quote

#: Nesting depth of a JSON value (summary.json needs 4).
MAX_JSON_DEPTH = 32
#: Length of a name (scenario, joint, segment, cost) read from a result.
MAX_NAME = 200
#: Sample rates above this (Hz) are refused (no controller runs faster).
MAX_RATE_HZ = 1e6
#: The key of summary.json that seals the set (:func:`drakerelax.io.read_result.seal`).
SET_KEY = "set"
FILES = ("summary.json", "trajectory.csv", "via_points.json")


class ResultFileError(DrakeRelaxError):
    """A result file that is missing, malformed or inconsistent (names file and field)."""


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


def _stop(value, where, key):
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
    "cost_name": check_name,  # known names and their units: check_cost_name (a layer up)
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


def check_cost_name(summary, where, costs):
    """Raise ResultFileError unless summary.json's ``cost_name`` is one of ``costs``
    (name → (function, units), the registry of :mod:`drakerelax.evaluation.costs`) and
    its ``units`` are that cost's. The caller passes the registry: io sits below it."""
    name = summary["cost_name"]
    if name not in costs:
        raise ResultFileError(
            f"{where}: cost_name: unknown cost {quote(name)} (known: {', '.join(costs)})"
        )
    if summary["units"] != costs[name][1]:
        raise ResultFileError(
            f"{where}: units: {quote(summary['units'])}, the units of {name} are {costs[name][1]}"
        )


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
