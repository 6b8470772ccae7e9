"""A saved result read back for export: trajectory.csv (and its ``segment`` column) and
summary.json, turned into q, q̇, q̈ at any rate.

Exporters never re-run anything: they read the files :func:`drakerelax.io.save` wrote.
Between the rows of trajectory.csv each segment (approach, motion, retract; or the motion
alone) is a C² cubic spline through its rows, clamped at rest at both ends (every segment
starts and ends at rest), so positions on the file's own grid are the file's values and
velocities and accelerations are second-order accurate in the sample period.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from drakerelax.errors import DrakeRelaxError
from drakerelax.io.read_result import (
    REQUIRED,
    check_summary,
    parse_trajectory_csv,
    read_result,
    segments_of,
)
from drakerelax.limits import MAX_SAMPLES


@dataclass
class SampledProgram:
    """A saved trajectory on an export grid: ``t`` (N,) s, ``k`` (N,) the integer grid
    index (t = k / rate_hz, except a last sample at the end off the grid), ``q, qd, qdd``
    (N, nq) in rad, rad/s, rad/s² (m... for prismatic joints)."""

    scenario: str
    joint_names: list
    rate_hz: float
    t: np.ndarray
    k: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    segments: list  #: ``{name, start_s, duration_s}`` each (one ``motion`` without a program)


class SavedTrajectory:
    """trajectory.csv and summary.json of a saved result.

    Parameters
    ----------
    csv_text, summary : str, dict
        The contents of trajectory.csv and summary.json.
    """

    def __init__(self, csv_text, summary):
        summary = check_summary(summary, "summary.json", required=REQUIRED[:2])
        self._init(summary, *parse_trajectory_csv(csv_text, summary))

    def _init(self, summary, names, t, q, segment):
        self.joint_names, self.t, self.q = names, t, q
        self.summary = summary
        self.scenario = summary.get("scenario", "scenario")
        self.sample_rate_hz = float(summary["sample_rate_hz"])
        self.segments = segments_of(summary)
        self.duration = float(self.t[-1])
        eps = 1e-9 * max(1.0, self.duration)
        self._splines = []
        for s in self.segments:
            start, stop = s["start_s"], s["start_s"] + s["duration_s"]
            rows_in = (self.t >= start - eps) & (self.t <= stop + eps)
            if np.count_nonzero(rows_in) < 2:
                raise DrakeRelaxError(f"trajectory.csv: segment '{s['name']}' has no rows")
            spline = CubicSpline(self.t[rows_in], self.q[rows_in], axis=0, bc_type="clamped")
            self._splines.append((start, stop, spline))

    @classmethod
    def read(cls, out_dir):
        """The saved result in ``out_dir`` (trajectory.csv and summary.json, validated by
        :func:`drakerelax.io.read_result.read_result`)."""
        saved = read_result(out_dir, via_points=False)
        out = cls.__new__(cls)
        out._init(saved.summary, saved.joint_names, saved.t, saved.q, saved.segment)
        return out

    def evaluate(self, t):
        """q, q̇, q̈ at times ``t`` (N,): each of shape (N, nq)."""
        t = np.asarray(t, float)
        out = [np.empty((t.size, len(self.joint_names))) for _ in range(3)]
        done = np.zeros(t.size, bool)
        for start, stop, spline in self._splines:
            mine = ~done & (t <= stop + 1e-12)
            local = np.clip(t[mine], start, stop)
            for order in range(3):
                out[order][mine] = spline(local, order)
            done |= mine
        return tuple(out)

    def sample(self, rate_hz=None):
        """The whole trajectory at ``rate_hz`` (default: the file's): :class:`SampledProgram`."""
        rate = float(rate_hz or self.sample_rate_hz)
        if not (rate > 0 and math.isfinite(rate)):
            raise DrakeRelaxError(f"--rate: must be a positive number of Hz, got {rate_hz}")
        count = self.duration * rate
        if count > MAX_SAMPLES:
            raise DrakeRelaxError(
                f"--rate: {rate:g} Hz over {self.duration:.6g} s makes {count:.3g} points, "
                f"more than {MAX_SAMPLES:,}"
            )
        n = int(math.floor(count + 1e-9))
        k = np.arange(n + 1)
        t = k / rate
        if count - n > 1e-9:  # the end, off the grid
            t = np.append(t, self.duration)
            k = np.append(k, -1)
        q, qd, qdd = self.evaluate(t)
        # On the file's own rows: its exact values (the spline passes through them).
        right = np.clip(np.searchsorted(self.t, t), 1, self.t.size - 1)
        row = np.where(np.abs(self.t[right - 1] - t) < np.abs(self.t[right] - t), right - 1, right)
        on_row = np.abs(self.t[row] - t) < 1e-9 / rate
        q[on_row] = self.q[row[on_row]]
        return SampledProgram(
            self.scenario, list(self.joint_names), rate, t, k, q, qd, qdd, self.segments
        )
