"""The optimisation result and the files it is saved to (DESIGN.md: summary.json,
trajectory.csv, via_points.json). Every file is written atomically: to a temporary file
in the same folder, then renamed, so an interrupted run never leaves half a file.
"""

import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drakerelax.volumes import angle_between


def write_atomically(path, text):
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    umask = os.umask(0)
    os.umask(umask)
    try:
        os.chmod(temporary, 0o666 & ~umask)  # mkstemp makes it owner-only; outputs are not
        with os.fdopen(handle, "w", newline="") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


@dataclass
class ViaPoint:
    """A via-point of a result, re-derived by forward kinematics from its IK solution."""
    index: int
    time: float
    q: np.ndarray
    position: np.ndarray          # p_WG, m
    quaternion_wxyz: np.ndarray   # R_WG
    inside: bool
    deviation_m: float            # distance from the volume's nominal position
    deviation_rad: float          # angle of the approach axis from the nominal one
    u: np.ndarray = field(default=None)

    def as_dict(self):
        return {"index": self.index, "time": float(self.time), "q": _floats(self.q),
                "position": _floats(self.position),
                "quaternion_wxyz": _floats(self.quaternion_wxyz), "inside": bool(self.inside),
                "deviation_m": float(self.deviation_m),
                "deviation_deg": math.degrees(self.deviation_rad)}


def _floats(values):
    return [float(v) for v in np.asarray(values).reshape(-1)]


def via_points_of(robot, volumes, evaluation):
    """The via-points of an evaluation, each checked against its volume by FK."""
    points = []
    times = evaluation.trajectory.via_times
    for index, (volume, q, u) in enumerate(zip(volumes, evaluation.q, evaluation.u)):
        X_WG = robot.tool_pose(q)
        X_nominal = volume.nominal_pose
        points.append(ViaPoint(
            index=index, time=float(times[index]), q=np.array(q),
            position=X_WG.translation(),
            quaternion_wxyz=X_WG.rotation().ToQuaternion().wxyz(),
            inside=volume.contains(X_WG),
            deviation_m=float(np.linalg.norm(X_WG.translation() - X_nominal.translation())),
            deviation_rad=angle_between(X_WG.rotation().matrix()[:, 2],
                                        X_nominal.rotation().matrix()[:, 2]),
            u=np.array(u)))
    return points


@dataclass
class Result:
    """What :func:`drakerelax.optimize` returns; the best path found on any stop.

    ``history`` has one entry per sweep, the first being the initial cost.
    """
    scenario: str
    cost_name: str
    units: str
    initial_cost: float
    cost: float
    history: list
    iterations: int
    evaluations: int
    wall_time_s: float
    trajectory: object
    via_points: list
    feasibility: object
    duration_s: float
    sample_rate_hz: float
    stopped_by: str = "iterations"
    initial_trajectory: object = None
    initial_via_points: list = None
    initial_feasibility: object = None
    motion_law: object = None
    initial_motion_law: object = None
    motion_law_history: list = None
    ik_solves: int = 0
    #: Speed envelopes (drakerelax.envelope.Envelope) of the final and the initial path
    #: under their laws; set by optimize on the final result only (None on callbacks).
    envelope: object = None
    initial_envelope: object = None
    #: Approach + motion + retract (drakerelax.approach.Program); when set, save() writes
    #: the whole program to trajectory.csv with a ``segment`` column.
    program: object = None
    #: The Scenario optimised (for the report: robot model, volumes, limits); not saved.
    scenario_object: object = field(default=None, repr=False, compare=False)

    @property
    def reduction(self):
        """initial cost / cost (≥ 1)."""
        return self.initial_cost / self.cost if self.cost > 0 else math.inf

    @property
    def feasible(self):
        return self.feasibility.ok

    def summary(self):
        """The contents of summary.json."""
        out = {
            "scenario": self.scenario, "cost_name": self.cost_name, "units": self.units,
            "initial_cost": float(self.initial_cost), "cost": float(self.cost),
            "iterations": int(self.iterations), "evaluations": int(self.evaluations),
            "wall_time_s": float(self.wall_time_s),
            "history": [float(c) for c in self.history],
            "duration_s": float(self.duration_s), "sample_rate_hz": float(self.sample_rate_hz),
            "feasible": bool(self.feasible),
            "violations": [v.as_dict() for v in self.feasibility.violations],
            "reduction": float(self.reduction), "stopped_by": self.stopped_by,
            "ik_solves": int(self.ik_solves),
            "motion_law": self.motion_law.describe() if self.motion_law else None,
        }
        if self.motion_law_history:
            out["motion_law_history"] = [float(c) for c in self.motion_law_history]
            out["motion_law_nodes"] = _floats(self.motion_law.values)
        if self.envelope is not None:
            e = self.envelope
            out.update({"min_duration_s": float(e.min_duration_s),
                        "envelope_margin": float(e.margin),
                        "envelope_margin_time_s": float(e.law.time_s),
                        "envelope_margin_sigma": float(e.law.sigma),
                        "envelope_limit": e.law.limit})
        if self.initial_envelope is not None:
            out["initial_envelope"] = self.initial_envelope.as_dict()
        if self.program is not None:
            out["segments"] = self.program.as_dict()
        return out

    def trajectory_csv(self):
        program = self.program is not None
        source = self.program if program else self.trajectory
        samples = source.sample(self.sample_rate_hz)
        header = ",".join(["t"] + list(samples.joint_names) + (["segment"] if program else []))
        rows = np.column_stack([samples.t, samples.q])
        # repr-precision floats: 17 significant digits, so others can differentiate.
        lines = [",".join(repr(float(v)) for v in row) for row in rows]
        if program:
            lines = [f"{line},{name}" for line, name in zip(lines, samples.segment)]
        return header + "\n" + "\n".join(lines) + "\n"

    def save(self, out_dir):
        """Write summary.json, trajectory.csv and via_points.json into ``out_dir``."""
        out_dir = Path(out_dir)
        write_atomically(out_dir / "trajectory.csv", self.trajectory_csv())
        write_atomically(out_dir / "via_points.json",
                         json.dumps([p.as_dict() for p in self.via_points], indent=1))
        write_atomically(out_dir / "summary.json", json.dumps(self.summary(), indent=1))
        return out_dir
