"""Robot-program export of a saved result: one module per format, registered in
:data:`FORMATS` (``drakerelax export OUT_DIR --format NAME``, ``Result.export``).

Every exporter reads what :func:`drakerelax.io.save` wrote (trajectory.csv with its
``segment`` column for a whole program, and summary.json), never the optimiser.
"""

import json
from pathlib import Path

from drakerelax.errors import DrakeRelaxError
from drakerelax.io.files import write_atomically
from drakerelax.io.program import ros2, rosbag2, urscript
from drakerelax.io.program.saved import SampledProgram, SavedTrajectory

#: Export formats: name -> module with ``DEFAULT_NAME`` and ``DEFAULT_RATE_HZ`` (None: the
#: saved file's rate), and either ``render(program)`` (a text file) or
#: ``write(program, path, topic)`` (a folder: the rosbag2 bag).
FORMATS = {"ros2": ros2, "rosbag2": rosbag2, "urscript": urscript}


def _format(name, argument="format"):
    """The module of format ``name`` (any case). ``argument`` is how the caller names the
    choice in a message: ``format`` in Python, ``--format`` on the command line."""
    key = name.lower() if isinstance(name, str) else name
    if key not in FORMATS:
        shown = f"{argument}={name!r}" if not argument.startswith("-") else f"{argument} {name}"
        raise DrakeRelaxError(f"{shown}: unknown format (known: {', '.join(FORMATS)})")
    return FORMATS[key]


def render(saved, format, rate_hz=None, argument="format"):
    """The text of ``saved`` (a :class:`SavedTrajectory`) in ``format`` at ``rate_hz``."""
    module = _format(format, argument)
    if not hasattr(module, "render"):
        raise DrakeRelaxError(f"{argument}: '{format}' writes a folder, not a text (use export)")
    program = saved.sample(rate_hz or module.DEFAULT_RATE_HZ)
    try:
        return module.render(program)
    except ValueError as error:
        raise DrakeRelaxError(str(error)) from None


def export(out_dir, format, rate_hz=None, out=None, *, topic=None, argument="format"):
    """Export the saved result in ``out_dir`` to ``out`` (default: ``out_dir /
    <the format's DEFAULT_NAME>``; a folder gets that name inside it). ``topic``: the
    rosbag2 format's topic (default ``rosbag2.DEFAULT_TOPIC``). Returns the path."""
    return _export(SavedTrajectory.read(out_dir), Path(out) if out else Path(out_dir),
                   format, rate_hz, topic, argument)  # fmt: skip


def export_result(result, path, format, rate_hz=None, *, topic=None):
    """Export a :class:`~drakerelax.search.results.Result` through the very files ``save``
    writes (rendered in memory): the same output as ``save`` then ``export``."""
    from drakerelax.io.outputs import summary, trajectory_csv

    saved = SavedTrajectory(trajectory_csv(result), json.loads(json.dumps(summary(result))))
    return _export(saved, Path(path), format, rate_hz, topic, "format")


def _export(saved, path, format, rate_hz, topic, argument):
    module = _format(format, argument)
    flag = "--topic" if argument.startswith("-") else "topic"
    if topic is not None and not hasattr(module, "write"):
        raise DrakeRelaxError(f"{flag}: only the rosbag2 format is published on a topic")
    if not hasattr(module, "write"):
        return write_export(render(saved, format, rate_hz, argument), path, module.DEFAULT_NAME)
    if topic is not None:
        module.check_topic(topic, flag)
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        path = path / module.DEFAULT_NAME  # a folder, not a bag: the bag goes inside it
    return module.write(saved.sample(rate_hz or module.DEFAULT_RATE_HZ), path, topic)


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
    "rosbag2",
    "urscript",
]
