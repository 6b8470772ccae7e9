"""What the placement search returns: every pose tried, the chosen scenario and its
optimisation, and the files it saves (placement.csv, best/)."""

import csv
import io as _io
from dataclasses import dataclass, field
from pathlib import Path

from drakerelax.search.placement.poses import Placement, with_absolute_model


@dataclass(frozen=True)
class PlacementResult:
    """What :func:`place` returns.

    Attributes
    ----------
    objective : str
    placements : list of Placement
        Every pose tried, in order (reference, samples, refinement).
    best : Placement
    reference : Placement or None
        The file's own base pose, when it lies in the region.
    spec : ScenarioSpec
        The chosen scenario: the base pose filled in and, for ``min_duration`` and
        ``both``, the law's duration set to the shortest feasible one (0.1 s steps).
    result : Result
        The optimisation of :attr:`spec` (what ``drakerelax optimize best/scenario.yaml``
        gives).
    duration_s : float
        The law's duration in :attr:`spec`.
    wall_time_s : float
    notes : list of str
    """

    scenario: object
    objective: str
    placements: list
    best: Placement
    reference: object
    spec: object
    result: object
    duration_s: float
    wall_time_s: float
    notes: list = field(default_factory=list)

    def placement_csv(self):
        """The contents of placement.csv: one row per pose tried."""
        stream = _io.StringIO()
        rows = [p.row() for p in self.placements]
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: repr(v) if isinstance(v, float) else v for k, v in row.items()})
        return stream.getvalue()

    def save(self, out_dir):
        """Write ``placement.csv`` into ``out_dir`` and the chosen scenario
        (``best/scenario.yaml``) with its optimisation's three files into ``out_dir/best``."""
        from drakerelax.io import write_atomically
        from drakerelax.scenario import dump_spec

        out_dir = Path(out_dir)
        write_atomically(out_dir / "placement.csv", self.placement_csv())
        spec = with_absolute_model(self.spec, self.scenario.base_dir)
        write_atomically(out_dir / "best" / "scenario.yaml", dump_spec(spec))
        self.result.save(out_dir / "best")
        return out_dir

    def line(self):
        """One line naming the best placement and its figures."""
        b, r = self.best, self.result
        x, y, z = b.position
        return (
            f"best base pose ({x:.3f}, {y:.3f}, {z:.3f}) m, yaw {b.yaw_deg:.1f}°: "
            f"{r.cost_name} {r.cost:.4g} {r.units} at T = {self.duration_s:g} s "
            f"({'feasible' if r.feasible else 'NOT feasible'}); shortest feasible duration "
            f"of the law's shape on its path {b.shortest_duration_s:.3f} s "
            f"(margin {b.margin:.3f} at T = {self.scenario.motion_law.duration:g} s)"
        )
