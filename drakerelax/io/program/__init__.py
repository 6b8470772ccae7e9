"""Robot-program export of a saved result: one module per format, registered in
:data:`FORMATS` (``drakerelax export OUT_DIR --format NAME``, ``Result.export``).

Every exporter reads what :func:`drakerelax.io.save` wrote (trajectory.csv with its
``segment`` column for a whole program, and summary.json), never the optimiser.
"""

import json
from pathlib import Path

from drakerelax.errors import DrakeRelaxError
from drakerelax.io.files import write_atomically
from drakerelax.io.program import ros2, urscript
from drakerelax.io.program.saved import SampledProgram, SavedTrajectory

#: Export formats: name -> module with ``render(program)``, ``DEFAULT_NAME`` and
#: ``DEFAULT_RATE_HZ`` (None: the saved file's rate).
FORMATS = {"ros2": ros2, "urscript": urscript}


def _format(name):
    if name not in FORMATS:
        raise DrakeRelaxError(f"--format: unknown format '{name}' (known: {', '.join(FORMATS)})")
    return FORMATS[name]


def render(saved, format, rate_hz=None):
    """The text of ``saved`` (a :class:`SavedTrajectory`) in ``format`` at ``rate_hz``."""
    module = _format(format)
    program = saved.sample(rate_hz or module.DEFAULT_RATE_HZ)
    try:
        return module.render(program)
    except ValueError as error:
        raise DrakeRelaxError(str(error)) from None


def export(out_dir, format, rate_hz=None, out=None):
    """Export the saved result in ``out_dir`` to ``out`` (default: ``out_dir /
    <the format's DEFAULT_NAME>``; a folder gets that name inside it). Returns the path."""
    module = _format(format)
    text = render(SavedTrajectory.read(out_dir), format, rate_hz)
    return write_export(text, Path(out) if out else Path(out_dir), module.DEFAULT_NAME)


def export_result(result, path, format, rate_hz=None):
    """Export a :class:`~drakerelax.search.results.Result` through the very files ``save``
    writes (rendered in memory): the same text as ``save`` then ``export``."""
    from drakerelax.io.outputs import summary, trajectory_csv

    module = _format(format)
    saved = SavedTrajectory(trajectory_csv(result), json.loads(json.dumps(summary(result))))
    return write_export(render(saved, format, rate_hz), Path(path), module.DEFAULT_NAME)


def write_export(text, path, default_name):
    path = Path(path)
    if path.is_dir():
        path = path / default_name
    write_atomically(path, text)
    return path


__all__ = [
    "FORMATS",
    "SampledProgram",
    "SavedTrajectory",
    "export",
    "export_result",
    "render",
    "ros2",
    "urscript",
]
