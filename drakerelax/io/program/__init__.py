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
from drakerelax.io.read_result import FILES, check_cost_name
from drakerelax.io.targets import check_output_file, check_output_folder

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


def export(
    out_dir, format, rate_hz=None, out=None, *, topic=None, force=True, costs=None,
    argument="format",
):  # fmt: skip
    """Export the saved result in ``out_dir`` to ``out`` (default: ``out_dir /
    <the format's DEFAULT_NAME>``; a folder gets that name inside it). Returns the path.

    The target may not be a symlink, device, FIFO or one of the result's own files, and
    replaces an existing file (or bag) only with ``force`` (:mod:`drakerelax.io.targets`).
    ``topic``: the rosbag2 format's topic (default ``rosbag2.DEFAULT_TOPIC``). With
    ``costs`` (the registry of :mod:`drakerelax.evaluation.costs`, which sits above this
    layer), summary.json's ``cost_name`` and ``units`` must be a known cost's.
    ``argument`` is how the caller names the format in a message (``--format`` on the
    command line)."""
    module = _format(format, argument)
    path = _target(Path(out) if out else Path(out_dir), module)
    sources = [Path(out_dir) / name for name in (*FILES, "scenario.yaml")]
    if hasattr(module, "write"):  # a bag is a folder: an existing bag is replaced whole
        check_output_folder(path, what="--out" if argument.startswith("-") else "out")
        if path.exists() and not force:
            raise DrakeRelaxError(f"--out: {path} exists; add --force to replace it")
    else:
        check_output_file(path, force=force, sources=sources)
    saved = SavedTrajectory.read(out_dir)
    if costs is not None:
        check_cost_name(saved.summary, Path(out_dir) / "summary.json", costs)
    return _export(saved, path, format, rate_hz, topic, argument)


def export_result(result, path, format, rate_hz=None, *, topic=None):
    """Export a :class:`~drakerelax.search.results.Result` through the very files ``save``
    writes (rendered in memory): the same output as ``save`` then ``export``."""
    from drakerelax.io.outputs import strict_json, summary, trajectory_csv

    module = _format(format)
    saved = SavedTrajectory(trajectory_csv(result), json.loads(strict_json(summary(result))))
    return _export(saved, _target(Path(path), module), format, rate_hz, topic, "format")


def _export(saved, path, format, rate_hz, topic, argument):
    module = _format(format, argument)
    flag = "--topic" if argument.startswith("-") else "topic"
    if topic is not None and not hasattr(module, "write"):
        raise DrakeRelaxError(f"{flag}: only the rosbag2 format is published on a topic")
    if not hasattr(module, "write"):
        return write_export(render(saved, format, rate_hz, argument), path)
    if topic is not None:
        module.check_topic(topic, flag)
    return module.write(saved.sample(rate_hz or module.DEFAULT_RATE_HZ), path, topic)


def _target(path, module):
    """``path``, or the format's default name inside it when it is a folder (and, for a
    bag format, not a bag itself)."""
    if not path.is_dir() or path.is_symlink():
        return path
    if hasattr(module, "write") and (path / "metadata.yaml").is_file():
        return path  # an existing bag, to be replaced
    return path / module.DEFAULT_NAME


def write_export(text, path, force=True):
    path = check_output_file(Path(path), force=force)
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
