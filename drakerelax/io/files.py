"""Atomic files: an interrupted run never leaves half a file, nor half a set of files.

Every output is written to a temporary file in the same folder (``.<name>.*.tmp``),
flushed to disk, then renamed over the target, so a reader sees either the complete old
or the complete new version.

A *set* of files (a result's three) is committed through a journal: every new file is
first written complete under its temporary name; then the journal
``.drakerelax-commit.json``, naming each temporary file and its target, is written
atomically (the commit point); then the temporary files are renamed over the targets
and the journal is removed. A folder without a journal therefore holds a complete set,
all old or all new; a folder with one is mid-commit, and :func:`recover` (which every
later write into the folder runs first) completes the new set from the journal, since
every file it names was complete before the journal existed. A process killed before
the commit point leaves only stale temporary files, which :func:`recover` removes.

:func:`output_lock` keeps two runs from writing into one folder at once (``fcntl``
lock on ``.drakerelax.lock``): the second gets a one-line error. The holder removes the
lock file before it lets the lock go, so a finished run leaves none; a process that
locked a file which was removed meanwhile sees that its inode is no longer the path's
and takes the new one.
"""

import contextlib
import fcntl
import json
import os
import re
import tempfile
from pathlib import Path

from drakerelax.errors import DrakeRelaxError

#: The journal of a set being committed (see the module's docstring).
JOURNAL = ".drakerelax-commit.json"
#: The lock file of a folder that a run writes into.
LOCK = ".drakerelax.lock"
_TEMPORARY = re.compile(r"\..+\.[A-Za-z0-9_]+\.tmp")
_held = {}  # folder → [file descriptor, depth]: the lock is re-entrant within a process


def write_atomically(path, text):
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        temporary = _write_temporary(path, text)
    except OSError as error:  # name the path given, not the temporary file
        raise OSError(error.errno, error.strerror, str(path)) from None
    try:
        os.replace(temporary, path)
    except BaseException as error:
        if os.path.exists(temporary):
            os.unlink(temporary)
        if isinstance(error, OSError):
            raise OSError(error.errno, error.strerror, str(path)) from None
        raise
    _sync_folder(path.parent)


def _write_temporary(path, text):
    """Write ``text`` completely to a new ``.<name>.*.tmp`` beside ``path``; its path."""
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    umask = os.umask(0)
    os.umask(umask)
    try:
        os.chmod(temporary, 0o666 & ~umask)  # mkstemp makes it owner-only; outputs are not
        with os.fdopen(handle, "w", newline="") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
    return temporary


def _sync_folder(folder):
    """Make the folder's renames durable (a crash of the machine, not only of the run)."""
    handle = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(handle)
    finally:
        os.close(handle)


def write_set(folder, contents):
    """Write several files into ``folder`` as one set: after any interruption, even a
    SIGKILL, the folder holds all the old versions or (after :func:`recover`) all the
    new ones.

    Parameters
    ----------
    folder : str or Path
    contents : dict of str to str
        File name → text.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with output_lock(folder):
        recover(folder)
        temporaries = {}
        try:
            for name, text in contents.items():
                temporaries[name] = Path(_write_temporary(folder / name, text)).name
            write_atomically(folder / JOURNAL, json.dumps({"rename": temporaries}))
        except BaseException:
            if not (folder / JOURNAL).exists():  # before the commit point: the old set stays
                for temporary in temporaries.values():
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(folder / temporary)
            raise
        _apply(folder)


def recover(folder):
    """Complete a set whose commit was interrupted, and remove stale temporary files.

    Returns
    -------
    bool
        Whether an interrupted commit was completed.
    """
    folder = Path(folder)
    completed = (folder / JOURNAL).exists()
    if completed:
        _apply(folder)
    for path in folder.glob(".*.tmp"):
        if _TEMPORARY.fullmatch(path.name):
            with contextlib.suppress(FileNotFoundError):
                path.unlink()
    return completed


def _apply(folder):
    """Rename every temporary file of the journal over its target, then drop the journal.

    Renaming is idempotent here: a temporary file already renamed is simply gone.
    """
    try:
        journal = json.loads((folder / JOURNAL).read_text())["rename"]
    except (ValueError, KeyError, TypeError):  # not ours: written atomically, so never torn
        journal = {}
    for name, temporary in journal.items():
        if os.path.exists(folder / temporary):
            os.replace(folder / temporary, folder / name)
    _sync_folder(folder)
    os.unlink(folder / JOURNAL)
    _sync_folder(folder)


@contextlib.contextmanager
def output_lock(folder):
    """Hold the write lock of ``folder`` (created if missing) for the ``with`` block.

    Raises
    ------
    DrakeRelaxError
        When another process holds it.
    """
    folder = Path(folder)
    key = str(folder.absolute())
    if key in _held:
        _held[key][1] += 1
        try:
            yield
        finally:
            _held[key][1] -= 1
        return
    created = not folder.exists()
    handle = _lock_file(folder)
    os.ftruncate(handle, 0)
    os.pwrite(handle, f"{os.getpid()}\n".encode(), 0)
    _held[key] = [handle, 1]
    try:
        yield
    finally:
        del _held[key]
        with contextlib.suppress(FileNotFoundError):
            os.unlink(folder / LOCK)  # still held: no other process can hold this file
        if created and not any(folder.iterdir()):
            folder.rmdir()  # nothing was written: leave no folder behind
        os.close(handle)  # releases the lock


def _lock_file(folder):
    """A descriptor of ``folder``'s lock file, exclusively locked; DrakeRelaxError when
    another process holds it."""
    while True:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            handle = os.open(folder / LOCK, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as error:
            raise DrakeRelaxError(f"{folder}: cannot write there: {error.strerror}") from None
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = os.pread(handle, 32, 0).decode(errors="replace").strip() or "?"
            os.close(handle)
            raise DrakeRelaxError(
                f"{folder}: another drakerelax run (pid {owner}) is writing its results "
                "there; wait for it to finish or choose another folder"
            ) from None
        try:
            current = os.stat(folder / LOCK)
        except FileNotFoundError:
            current = None
        mine = os.fstat(handle)
        if current is not None and (current.st_ino, current.st_dev) == (mine.st_ino, mine.st_dev):
            return handle
        os.close(handle)  # its holder removed it before we locked it: take the new one
