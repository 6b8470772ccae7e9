"""Result folders as input: the one validating reader of ``summary.json``,
``trajectory.csv`` and ``via_points.json`` (``drakerelax check``, the pytest plugin,
``export``, ``batch``'s summary).

A result folder may have been edited, truncated, mixed with another run's files or
written by an attacker, so nothing in it is trusted:

* every file's size is checked before it is read (:data:`MAX_JSON_BYTES`,
  :data:`MAX_CSV_BYTES`), JSON is strict (no NaN/Infinity literals, no duplicate keys,
  nesting bounded), text is UTF-8;
* every field drakerelax reads has its type, range and finiteness checked; a number
  anywhere in summary.json must be finite;
* trajectory.csv's time column starts at 0 and steps by exactly one period of the
  declared ``sample_rate_hz`` within each segment (the end of a segment may be off the
  grid), so no row is missing, repeated or moved; every position is finite;
* via_points.json holds one record per via-point, each with a q of the trajectory's
  joint count, inside the duration;
* the three files are one set: the writer (:func:`drakerelax.io.outputs.result_files`)
  seals summary.json with a set id and the SHA-256 of the other two, and a read is a
  snapshot: a folder whose files change while they are read (or that holds a commit
  journal) is read again, so a reader never mixes two sets; files that stay of two
  sets (mixed or edited by hand) are reported.

Every defect is a :class:`ResultFileError` (a one-line ``DrakeRelaxError``) that names
the file and the field. The field checks live in :mod:`~drakerelax.io.result_fields`
(JSON, summary.json) and :mod:`~drakerelax.io.result_rows` (trajectory.csv,
via_points.json); this module reads the folder.
"""

import hashlib
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from drakerelax.io.result_fields import (
    FILES,
    MAX_JSON_DEPTH,
    REQUIRED,
    SET_KEY,
    ResultFileError,
    _text,
    check_cost_name,
    check_name,
    check_summary,
    parse_json,
    segments_of,
)
from drakerelax.io.result_rows import check_via_points, parse_trajectory_csv

#: summary.json and via_points.json larger than this are refused unread (bytes).
MAX_JSON_BYTES = 16 * 1024 * 1024
#: trajectory.csv larger than this is refused unread (bytes): 10⁶ rows of 6 joints at
#: 17 digits are about 130 MB, the sample limit's worth.
MAX_CSV_BYTES = 160 * 1024 * 1024
#: How often a reader re-reads a set that is being rewritten, and how long it waits.
READ_ATTEMPTS = 40
READ_PAUSE_S = 0.05

__all__ = [
    "FILES", "MAX_JSON_DEPTH", "REQUIRED", "ResultFileError", "SavedResult", "check_cost_name",
    "check_name", "check_summary", "check_via_points", "parse_json", "parse_trajectory_csv",
    "read_result", "read_summary", "seal", "segments_of",
]  # fmt: skip


class _TornRead(ResultFileError):
    """The files are of two sets (or the folder is mid-commit): worth reading again."""


@dataclass
class SavedResult:
    """A validated result folder.

    Attributes
    ----------
    folder : Path or None
    summary : dict
        summary.json, validated (see :func:`check_summary`).
    joint_names : list of str
    t : ndarray, shape (N,)
    q : ndarray, shape (N, nq)
    segment : list of str or None
        The ``segment`` column of a robot program.
    via_points : list of dict or None
        via_points.json, validated (None when not read).
    mismatch : str or None
        Why the files are not the set summary.json was sealed with (see
        :func:`read_result`).
    """

    folder: Optional[Path]
    summary: dict
    joint_names: list
    t: np.ndarray
    q: np.ndarray
    segment: Optional[list]
    via_points: Optional[list]
    mismatch: Optional[str] = None  #: why the files are not one sealed set, or None

    @property
    def segments(self):
        """``{name, start_s, duration_s}`` each (one ``motion`` without a program)."""
        return segments_of(self.summary)


def seal(summary, texts):
    """``summary`` with the set it belongs to: an id and the SHA-256 of each other file
    of ``texts`` (file name → text)."""
    digests = {name: _sha256(text.encode()) for name, text in sorted(texts.items())}
    # The id is derived from the contents, so the same run saved twice writes the same
    # files (reproducible), and two different sets never share an id.
    set_id = _sha256("".join(digests.values()).encode())[:32]
    return {**summary, SET_KEY: {"id": set_id, "sha256": digests}}


def _sha256(data):
    return hashlib.sha256(data).hexdigest()


# -- reading a folder --------------------------------------------------------------------
def read_result(folder, via_points=True, mismatch="error"):
    """Read and validate the result in ``folder``: :class:`SavedResult`.

    A read is a snapshot: the files' identities (inode, size, mtime) are the same before
    and after it and no commit journal is there, else it is read again (a writer was
    renaming a new set in). Files that stay of two sets -- mixed or edited by hand --
    are an error, or with ``mismatch="report"`` the result's ``mismatch`` line.

    Raises
    ------
    ResultFileError
    """
    folder = Path(folder)
    names = FILES if via_points else FILES[:2]
    for attempt in range(READ_ATTEMPTS):
        try:
            saved = _read_once(folder, names)
        except _TornRead:
            if attempt == READ_ATTEMPTS - 1:
                raise
            time.sleep(READ_PAUSE_S)
            continue
        if saved.mismatch and mismatch == "error":
            raise ResultFileError(saved.mismatch)
        return saved


def read_summary(folder):
    """summary.json of ``folder`` alone, validated (for a batch's table)."""
    path = Path(folder) / "summary.json"
    return check_summary(parse_json(_read_bytes(path, MAX_JSON_BYTES), path), path)


def _identities(folder, names):
    import os

    out = []
    for name in names:
        try:
            info = os.stat(folder / name)
            out.append((info.st_ino, info.st_size, info.st_mtime_ns))
        except OSError:
            out.append(None)
    return out


def _read_once(folder, names):
    from drakerelax.io.files import JOURNAL

    names = sorted(names, key=_order)  # trajectory.csv first: its absence says the most
    before = _identities(folder, names)
    if (folder / JOURNAL).exists():
        raise _TornRead(
            f"{folder}: a set of result files is being committed there (or its commit was "
            f"interrupted: {JOURNAL}; the next drakerelax write into the folder completes it)"
        )
    data = {name: _read_bytes(folder / name, _limit(name)) for name in names}
    if _identities(folder, names) != before or (folder / JOURNAL).exists():
        raise _TornRead(f"{folder}: the result files changed while they were read")
    where = folder / "summary.json"
    summary = check_summary(parse_json(data["summary.json"], where), where)
    mismatch = _set_mismatch(folder, summary, data)
    names_, t, q, segment = parse_trajectory_csv(
        _text(data["trajectory.csv"], folder / "trajectory.csv"),
        summary,
        folder / "trajectory.csv",
    )
    points = None
    if "via_points.json" in data:
        where = folder / "via_points.json"
        points = check_via_points(
            parse_json(data["via_points.json"], where), len(names_), summary, where
        )
    return SavedResult(folder, summary, names_, t, q, segment, points, mismatch)


def _order(name):
    return ("trajectory.csv", "via_points.json", "summary.json").index(name)


def _limit(name):
    return MAX_CSV_BYTES if name.endswith(".csv") else MAX_JSON_BYTES


def _read_bytes(path, limit):
    """The bytes of a regular file of at most ``limit`` bytes (checked before reading)."""
    import os
    import stat

    try:
        handle = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise ResultFileError(
            f"{path}: not found (write it with result.save(DIR) or optimize --out DIR)"
        ) from None
    except OSError as error:
        raise ResultFileError(f"{path}: cannot be read: {error.strerror}") from None
    try:
        info = os.fstat(handle)
        if not stat.S_ISREG(info.st_mode):
            raise ResultFileError(f"{path}: not a regular file")
        if info.st_size > limit:
            raise ResultFileError(
                f"{path}: {info.st_size:,} bytes, more than the {limit:,} allowed"
            )
        with os.fdopen(os.dup(handle), "rb") as stream:
            data = stream.read(limit + 1)
    except OSError as error:
        raise ResultFileError(f"{path}: cannot be read: {error.strerror}") from None
    finally:
        os.close(handle)
    if len(data) > limit:  # grew while it was read
        raise ResultFileError(f"{path}: more than the {limit:,} bytes allowed")
    return data


def _set_mismatch(folder, summary, data):
    """None when the files are the ones summary.json was sealed with (or it was not
    sealed: written before results were), else the line that says which is not."""
    sealed = summary.get(SET_KEY)
    if sealed is None:
        return None
    for name, digest in sealed["sha256"].items():
        if name in data and _sha256(data[name]) != digest:
            return (
                f"{folder / name}: not the file summary.json was written with (set "
                f"{sealed['id']}): it comes from another run, or it was changed"
            )
    return None
