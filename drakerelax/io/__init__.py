"""Files: atomic writes and sets of files, the write lock, and the output formats of a
result."""

from drakerelax.io.files import output_lock, recover, write_atomically, write_set
from drakerelax.io.outputs import save, strict_json, summary, trajectory_csv, via_points_json

__all__ = [
    "output_lock",
    "recover",
    "save",
    "strict_json",
    "summary",
    "trajectory_csv",
    "via_points_json",
    "write_atomically",
    "write_set",
]
