"""Where a command may write: checks of an output path before anything is written.

An output replaces its target by a rename (:func:`drakerelax.io.write_atomically`), which
would turn a symlink, a device or a FIFO into a regular file (as root, ``--out
/dev/null`` would replace the system's /dev/null) and would silently overwrite the very
result being exported. So a file target must be a regular file or not exist yet, must
not be one of the files it is made from, and replaces an existing file only when asked
(``--force``); a folder target must be a folder (not a symlink to one) or not exist yet.
Every message names the path as it was given.
"""

import os
import stat
from pathlib import Path

from drakerelax.errors import DrakeRelaxError
from drakerelax.limits import quote


def _kind(mode):
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def check_output_file(path, *, force=False, sources=(), what="--out"):
    """Raise DrakeRelaxError unless ``path`` may be written as a new or replaced file.

    Parameters
    ----------
    path : str or Path
        The target, as the user gave it.
    force : bool
        Whether an existing regular file may be replaced.
    sources : iterable of str or Path
        Files the output is made from (the result's own files): never a target.
    what : str
        The option named in the message.
    """
    path = Path(path)
    shown = quote(str(path))
    info = _lstat(path, what)
    if info is not None:
        if stat.S_ISLNK(info.st_mode):
            raise DrakeRelaxError(f"{what}: {shown} is a symbolic link; give the file itself")
        if not stat.S_ISREG(info.st_mode):
            raise DrakeRelaxError(f"{what}: {shown} is {_kind(info.st_mode)}, not a file")
    for source in sources:
        if _same(path, Path(source)):
            raise DrakeRelaxError(
                f"{what}: {shown} is {Path(source).name}, one of the files being read"
            )
    if info is not None and not force:
        raise DrakeRelaxError(f"{what}: {shown} exists; add --force to replace it")
    parent = path.parent
    if parent.exists() and not parent.is_dir():
        raise DrakeRelaxError(f"{what}: {quote(str(parent))} is not a folder")
    return path


def check_output_folder(path, what="--out"):
    """Raise DrakeRelaxError unless ``path`` is a folder or may become one (no symlink,
    file, device or FIFO there, nor on the way to it)."""
    path = Path(path)
    info = _lstat(path, what)
    if info is not None:
        if stat.S_ISLNK(info.st_mode):
            raise DrakeRelaxError(
                f"{what}: {quote(str(path))} is a symbolic link; give the folder itself"
            )
        if not stat.S_ISDIR(info.st_mode):
            kind = "a file" if stat.S_ISREG(info.st_mode) else _kind(info.st_mode)
            raise DrakeRelaxError(f"{what}: {quote(str(path))} is {kind}, not a folder")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise DrakeRelaxError(f"{what}: {quote(str(parent))} is a file, not a folder")
            break
    return path


def _lstat(path, what):
    """``path``'s own status (a symlink's, not its target's), or None when nothing is
    there; any other error is one line naming the path as given."""
    try:
        return os.lstat(path)
    except FileNotFoundError:
        return None
    except OSError as error:
        raise DrakeRelaxError(f"{what}: {quote(str(path))}: {error.strerror}") from None


def _same(a, b):
    """Whether ``a`` and ``b`` name one file (by path, or by inode: a hard link)."""
    try:
        if os.path.realpath(a) == os.path.realpath(b):
            return True
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False
