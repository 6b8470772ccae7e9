"""The output files of a result (DESIGN.md): ``summary.json``, ``trajectory.csv``,
``via_points.json`` and ``parameters.json`` (what a warm start continues from), written
as one atomic set.

These functions read a :class:`~drakerelax.search.results.Result` by its documented fields
and know nothing else of the search.
"""

import json
import math
from pathlib import Path

import numpy as np

from drakerelax.io.files import write_set

#: Where a value could not be written as a JSON number, the dict that holds it gets this
#: key: the names of such values with the reason (JSON has no inf or NaN).
NULL_REASONS = "null_reasons"


def floats(values):
    """A flat list of Python floats (for JSON)."""
    return [float(v) for v in np.asarray(values).reshape(-1)]


def summary(result):
    """The contents of summary.json, as a dict."""
    out = {
        "scenario": result.scenario.name,
        "method": result.method,
        "cost_name": result.cost_name,
        "units": result.units,
        "initial_cost": float(result.initial_cost),
        "cost": float(result.cost),
        "iterations": int(result.iterations),
        "evaluations": int(result.evaluations),
        "jacobians": int(result.jacobians),
        "wall_time_s": float(result.wall_time_s),
        "history": [float(c) for c in result.history],
        "duration_s": float(result.duration_s),
        "sample_rate_hz": float(result.sample_rate_hz),
        "feasible": bool(result.feasible),
        "violations": [v.as_dict() for v in result.feasibility.violations],
        "unchecked": list(getattr(result, "unchecked", [])),
        "reduction": float(result.reduction),
        "stopped_by": result.stopped_by.value,
        "ik_solves": int(result.ik_solves),
        "motion_law": result.motion_law.describe() if result.motion_law else None,
    }
    if result.clearance is not None:
        out.update(result.clearance.as_dict())
        out["initial_clearance"] = result.initial_clearance.as_dict()
    robot = getattr(result.scenario, "robot", None)
    if robot is not None:
        out["ik"] = robot.ik_solver  # the via-points' IK: "analytic" (closed form) or "drake"
    if result.notes:
        out["notes"] = list(result.notes)
    if result.restoration_history:
        out["restoration_history"] = [dict(entry) for entry in result.restoration_history]
    if result.motion_law_history:
        out["motion_law_history"] = [float(c) for c in result.motion_law_history]
    if getattr(result.motion_law, "kind", None) == "nodes":
        # Case B and C: the law the trajectory was built with, node by node.
        out["motion_law_nodes"] = floats(result.motion_law.values)
    if result.envelope is not None:
        e = result.envelope
        out.update(
            {
                "min_duration_s": float(e.min_duration_s),
                "envelope_margin": float(e.margin),
                "envelope_margin_time_s": float(e.law.time_s),
                "envelope_margin_sigma": float(e.law.sigma),
                "envelope_limit": e.law.limit,
            }
        )
    if result.initial_envelope is not None:
        out["initial_envelope"] = result.initial_envelope.as_dict()
    if result.program is not None:
        out["segments"] = result.program.as_dict()
    return out


def grid_times(t, rate_hz):
    """Times on the grid as exactly k / rate_hz from the integer k (a program's segment
    offsets are sums of floats: 1.1280000000000001 becomes 1.128); off-grid times (a
    duration that is no whole number of periods) are kept as they are."""
    t = np.asarray(t, float)
    k = np.rint(t * rate_hz)
    return np.where(np.abs(t * rate_hz - k) < 1e-6, k / rate_hz, t)


def trajectory_csv(result):
    """The contents of trajectory.csv: ``t,<joints>`` at the sample rate, 17 digits; with
    a robot program, the whole program and a ``segment`` column."""
    program = result.program is not None
    source = result.program if program else result.trajectory
    samples = source.sample(result.sample_rate_hz)
    header = ",".join(["t"] + list(samples.joint_names) + (["segment"] if program else []))
    rows = np.column_stack([grid_times(samples.t, result.sample_rate_hz), samples.q])
    # repr-precision floats: 17 significant digits, so others can differentiate.
    lines = [",".join(repr(float(v)) for v in row) for row in rows]
    if program:
        lines = [f"{line},{name}" for line, name in zip(lines, samples.segment)]
    return header + "\n" + "\n".join(lines) + "\n"


def strict_json(value):
    """``value`` as strict JSON text (RFC 8259): a non-finite number is written as null,
    and the dict that holds it names it under :data:`NULL_REASONS`."""
    return json.dumps(_finite(value), indent=1, allow_nan=False)


def _finite(value):
    if isinstance(value, dict):
        out, reasons = {}, {}
        for key, item in value.items():
            if isinstance(item, float) and not math.isfinite(item):
                out[key] = None
                reasons[key] = "not a number" if math.isnan(item) else f"{item} (unbounded)"
            else:
                out[key] = _finite(item)
        if reasons:
            out[NULL_REASONS] = {**out.get(NULL_REASONS, {}), **reasons}
        return out
    if isinstance(value, (list, tuple)):
        return [_finite(item) for item in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None  # in a list: its dict (if any) cannot name it by key
    return value


def via_points_json(result):
    """The contents of via_points.json."""
    return strict_json([p.as_dict() for p in result.via_points])


def parameters(result):
    """The contents of parameters.json, as a dict: each volume's parameters and IK
    solution, and the motion law (its node values when it is a ``nodes`` law), so that
    :mod:`drakerelax.search.warm_start` can continue the result."""
    law = result.motion_law
    described = None
    if law is not None:
        described = {"kind": law.kind, "duration": float(law.duration)}
        if law.kind == "nodes":
            described["values"] = floats(law.values)
    volumes = result.scenario.volumes
    return {
        "scenario": result.scenario.name,
        "cost": float(result.cost),
        "volumes": [
            {
                "index": p.index,
                "kind": volume.kind,
                "parameter_names": list(volume.parameter_names),
                "u": floats(p.u),
                "lower": floats(volume.lower),
                "upper": floats(volume.upper),
                "q": floats(p.q),
            }
            for p, volume in zip(result.via_points, volumes)
        ],
        "motion_law": described,
    }


def result_files(result):
    """The files of ``result`` (name → text): the three a reader reads, summary.json
    sealed with the set id and the digests of the other two
    (:func:`drakerelax.io.read_result.seal`), so a reader can tell a set from a mix of
    two; and parameters.json, what a warm start continues from."""
    from drakerelax.io.read_result import seal

    texts = {"trajectory.csv": trajectory_csv(result), "via_points.json": via_points_json(result)}
    return {
        **texts,
        "summary.json": strict_json(seal(summary(result), texts)),
        # Written in the same set, outside the seal (the reader's files are the three).
        "parameters.json": strict_json(parameters(result)),
    }


def save(result, out_dir):
    """Write summary.json, trajectory.csv, via_points.json and parameters.json into
    ``out_dir``, as one set: after any interruption the folder holds all the old files
    or all the new ones (:func:`drakerelax.io.files.write_set`)."""
    out_dir = Path(out_dir)
    write_set(out_dir, result_files(result))
    return out_dir
