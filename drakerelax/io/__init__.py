"""Files: atomic writes and the output formats of a result."""

from drakerelax.io.files import write_atomically
from drakerelax.io.outputs import save, summary, trajectory_csv, via_points_json

__all__ = ["save", "summary", "trajectory_csv", "via_points_json", "write_atomically"]
