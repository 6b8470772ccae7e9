"""The user's cache folder: results that are costly to compute and depend only on their
inputs (the collision spheres generated from a model's geometry), kept by content hash.

The folder is ``$DRAKERELAX_CACHE_DIR`` when set (tests point it at a temporary folder),
else the platform's user cache folder (``platformdirs.user_cache_dir("drakerelax")``:
``~/.cache/drakerelax`` on Linux). A file is named by the SHA-256 of everything its
contents depend on, written through a temporary file and a rename, so two processes
computing the same entry at once never leave half a file, and a stale entry cannot be
read for changed inputs. A folder that cannot be written is no error: the value is
then computed again next time.
"""

import hashlib
import io
import os
import tempfile

import numpy as np


def cache_dir(kind):
    """The cache folder of one kind of entry (``spheres``, ...); not created here. The
    root is the meshes' (:func:`drakerelax.robot.mesh_cache.cache_dir`), one folder for
    everything drakerelax caches."""
    from drakerelax.robot.mesh_cache import cache_dir as root

    return root() / kind


def content_key(*parts):
    """The SHA-256 hex digest of ``parts`` (bytes, str, numbers or arrays), in order."""
    digest = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray):
            data = np.ascontiguousarray(part, float).tobytes()
        elif isinstance(part, bytes):
            data = part
        else:
            data = repr(part).encode()
        digest.update(len(data).to_bytes(8, "little"))
        digest.update(data)
    return digest.hexdigest()


def load_arrays(kind, key):
    """The arrays stored under ``key`` (a dict), or None when there is no such entry."""
    path = cache_dir(kind) / f"{key}.npz"
    try:
        with np.load(path) as data:
            return {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError):  # missing, or unreadable: compute again
        return None


def store_arrays(kind, key, **arrays):
    """Store ``arrays`` under ``key`` atomically; False when the folder is not writable."""
    folder = cache_dir(kind)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    temporary = None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=f".{key}.", suffix=".tmp")
        with os.fdopen(handle, "wb") as stream:
            stream.write(buffer.getvalue())
        os.replace(temporary, folder / f"{key}.npz")
    except OSError:
        if temporary is not None and os.path.exists(temporary):
            os.unlink(temporary)
        return False
    return True
