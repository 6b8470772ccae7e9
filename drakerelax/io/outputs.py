"""The three output files of a result (DESIGN.md): ``summary.json``, ``trajectory.csv``
and ``via_points.json``, each written atomically.

These functions read a :class:`~drakerelax.results.Result` by its documented fields
and know nothing else of the search.
"""

import json
from pathlib import Path

import numpy as np

from drakerelax.io.files import write_atomically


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
        "wall_time_s": float(result.wall_time_s),
        "history": [float(c) for c in result.history],
        "duration_s": float(result.duration_s),
        "sample_rate_hz": float(result.sample_rate_hz),
        "feasible": bool(result.feasible),
        "violations": [v.as_dict() for v in result.feasibility.violations],
        "reduction": float(result.reduction),
        "stopped_by": result.stopped_by.value,
        "ik_solves": int(result.ik_solves),
        "motion_law": result.motion_law.describe() if result.motion_law else None,
    }
    if result.notes:
        out["notes"] = list(result.notes)
    if result.motion_law_history:
        out["motion_law_history"] = [float(c) for c in result.motion_law_history]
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


def trajectory_csv(result):
    """The contents of trajectory.csv: ``t,<joints>`` at the sample rate, 17 digits; with
    a robot program, the whole program and a ``segment`` column."""
    program = result.program is not None
    source = result.program if program else result.trajectory
    samples = source.sample(result.sample_rate_hz)
    header = ",".join(["t"] + list(samples.joint_names) + (["segment"] if program else []))
    rows = np.column_stack([samples.t, samples.q])
    # repr-precision floats: 17 significant digits, so others can differentiate.
    lines = [",".join(repr(float(v)) for v in row) for row in rows]
    if program:
        lines = [f"{line},{name}" for line, name in zip(lines, samples.segment)]
    return header + "\n" + "\n".join(lines) + "\n"


def via_points_json(result):
    """The contents of via_points.json."""
    return json.dumps([p.as_dict() for p in result.via_points], indent=1)


def save(result, out_dir):
    """Write summary.json, trajectory.csv and via_points.json into ``out_dir``."""
    out_dir = Path(out_dir)
    write_atomically(out_dir / "trajectory.csv", trajectory_csv(result))
    write_atomically(out_dir / "via_points.json", via_points_json(result))
    write_atomically(out_dir / "summary.json", json.dumps(summary(result), indent=1))
    return out_dir
