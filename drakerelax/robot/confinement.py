"""What a model file may make drakerelax read: the files it names, confined.

A model is input like any other. A ``package://`` URL is confined to its package: no
``..``, ``.`` or empty segment, and the file it names -- symlinks resolved -- lies inside
the package's own folder. A mesh (``<mesh filename>``, SDFormat ``<uri>``) is read only
from inside the resolved package it names or, for a relative or ``file://`` reference,
from inside the model's folder (or a package that holds the model), symlinks resolved,
so a ``secret.obj`` linked to another file of the machine never reaches a report. Every
file's size is bounded before anything reads it (:data:`MAX_MODEL_BYTES` for models,
:data:`MAX_MESH_BYTES` for meshes).
"""

import stat
from pathlib import Path

from drakerelax.errors import ModelError
from drakerelax.limits import MAX_MODEL_BYTES, quote

#: Mesh files larger than this are refused before they are read (bytes).
MAX_MESH_BYTES = 50 * 1024 * 1024
_SCHEMES = ("package://", "model://")


def package_file(package_map, url, what="robot.model"):
    """The file a ``package://`` (or ``model://``) URL names, confined to its package.

    Raises
    ------
    ModelError
        For a ``..``, ``.`` or empty segment, an unknown package, a file outside the
        package once symlinks are resolved, or a file that is missing or too large.
    """
    scheme = next(s for s in _SCHEMES if url.startswith(s))
    package, _, relative = url[len(scheme) :].partition("/")
    parts = relative.split("/")
    if not package or any(p in ("", ".", "..") for p in parts) or "\\" in relative:
        raise ModelError(
            f"{what}: {quote(url)}: a {scheme} URL names a file inside its package "
            "('..', '.' and empty segments are not allowed)"
        )
    if not package_map.Contains(package):
        raise ModelError(
            f"{what}: {quote(url, 300)}: unknown package {quote(package)} (give "
            f"robot.packages: {{{package}: FOLDER}}, or put it on ROS_PACKAGE_PATH)"
        )
    root = Path(package_map.GetPath(package)).resolve()
    path = (root / relative).resolve()
    if not path.is_relative_to(root):
        raise ModelError(f"{what}: {quote(url)}: leads outside its package (a symbolic link)")
    return checked_size(path, MAX_MODEL_BYTES if what == "robot.model" else MAX_MESH_BYTES, what)


def package_root(package_map, url):
    """The resolved folder of the package a ``package://`` URL names."""
    scheme = next(s for s in _SCHEMES if url.startswith(s))
    return Path(package_map.GetPath(url[len(scheme) :].partition("/")[0])).resolve()


def checked_size(path, limit, what):
    """``path`` if it is a regular file of at most ``limit`` bytes (checked unread)."""
    try:
        info = Path(path).stat()
    except OSError as error:
        raise ModelError(f"{what}: {quote(Path(path).name)}: {error.strerror}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ModelError(f"{what}: {quote(Path(path).name)}: not a regular file")
    if info.st_size > limit:
        raise ModelError(
            f"{what}: {quote(Path(path).name)}: {info.st_size:,} bytes, more than the "
            f"{limit:,} allowed"
        )
    return path


def check_references(root, model_path, package_map, package_root=None):
    """Raise ModelError unless every mesh the parsed model ``root`` (an ElementTree
    element) names is a bounded regular file inside its package or the model's folder
    (or ``package_root``, the package the model itself was named through).

    A mesh of an unknown package, or one that does not exist, is left to the model's
    preparation (:func:`drakerelax.robot.model_files.prepare`), which names it whole with
    the fix: there is nothing to read, so nothing to confine."""
    model_path = Path(model_path).resolve()
    name = quote(model_path.name)
    homes = [model_path.parent] + ([Path(package_root).resolve()] if package_root else [])
    for element in root.iter():
        tag = element.tag if isinstance(element.tag, str) else ""
        reference = element.get("filename") if tag == "mesh" else None
        if tag == "uri" and not len(element):
            reference = (element.text or "").strip()
        if not reference:
            continue
        what = f"robot.model: {name}: <{tag}> {quote(reference, 300)}"  # the URL whole
        if reference.startswith(_SCHEMES):
            if package_map is None:
                raise ModelError(f"{what}: no package map to resolve it")
            package, _, relative = reference.split("://", 1)[1].partition("/")
            if package and package_map.Contains(package):
                if (Path(package_map.GetPath(package)) / relative).exists():
                    package_file(package_map, reference, what)
            continue
        if reference.startswith("file://"):
            reference = reference[len("file://") :]
        elif "://" in reference:
            raise ModelError(f"{what}: only package://, model:// and file paths are read")
        path = (model_path.parent / reference).resolve()
        if not any(path.is_relative_to(home) for home in homes):
            raise ModelError(
                f"{what}: lies outside the model's folder and its package (symbolic links "
                "resolved); meshes are read only from there"
            )
        if path.exists():  # a missing file: the model's preparation names it whole
            checked_size(path, MAX_MESH_BYTES, what)
