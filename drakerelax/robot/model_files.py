"""A model file as Drake should read it: a ``.xacro`` expanded (the ``xacro`` package,
with ``$(find pkg)`` resolved through the same ``PackageMap`` as ``package://``), and
meshes Drake cannot use (STL and COLLADA collision meshes, STL visual meshes) replaced
by their cached OBJ conversions (:mod:`drakerelax.robot.mesh_cache`).

A model that needs neither is left alone: Drake reads the file itself, as before.
"""

import contextlib
import io
import logging
import threading
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from drakerelax.errors import ModelError
from drakerelax.limits import one_line
from drakerelax.robot.mesh_cache import as_obj, needs_conversion
from drakerelax.robot.packages import resolve_url

#: xacro keeps its state in module globals: one expansion at a time per process.
_XACRO_LOCK = threading.Lock()


def is_xacro(path):
    return str(path).lower().endswith(".xacro")


def expand_xacro(path, packages, arguments=None):
    """The URDF text of the xacro file ``path`` with ``arguments`` ({name: value}, the
    ``<xacro:arg>`` values) and ``$(find pkg)`` looked up in ``packages`` (a PackageMap)."""
    import xacro
    from xacro import substitution_args

    def find(name):
        if not packages.Contains(name):
            raise ModelError(
                f"robot.model: {Path(path).name}: $(find {name}): unknown package '{name}' "
                f"(give robot.packages: {{{name}: FOLDER}}, or put it on ROS_PACKAGE_PATH)"
            )
        return packages.GetPath(name)

    mappings = {str(k): _argument_text(v) for k, v in (arguments or {}).items()}
    said = io.StringIO()  # xacro's warnings (deprecated syntax, ...): logged, not printed
    with _XACRO_LOCK, _replaced(substitution_args, find), contextlib.redirect_stderr(said):
        try:
            document = xacro.process_file(str(path), mappings=mappings)
        except ModelError:
            raise
        except Exception as error:  # XacroException, expat's errors, a NameError in an expression
            raise ModelError(
                f"robot.model: {Path(path).name}: xacro: {one_line(error, 300)}"
            ) from None
    if said.getvalue().strip():
        logging.getLogger("drakerelax").info("xacro %s: %s", path, one_line(said.getvalue()))
    return document.toxml()


def _argument_text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


@contextlib.contextmanager
def _replaced(substitution_args, find):
    """xacro's package look-up (ament's, for ROS 2) replaced by ``find`` meanwhile."""
    saved = substitution_args._eval_find, substitution_args._eval_dict.get("find")
    substitution_args._eval_find = find
    substitution_args._eval_dict["find"] = find
    try:
        yield
    finally:
        substitution_args._eval_find = saved[0]
        substitution_args._eval_dict["find"] = saved[1]


def mesh_elements(root):
    """``(role, where, get, set)`` for every mesh of a URDF or SDFormat tree: role
    "collision" or "visual", ``where`` names it, ``get()`` is its URL and ``set(url)``
    replaces it."""
    out = []
    for parent in root.iter():
        tag = parent.tag if isinstance(parent.tag, str) else ""
        if tag not in ("collision", "visual"):
            continue
        owner = parent.get("name") or tag
        for mesh in parent.iter("mesh"):
            if mesh.get("filename") is not None:  # URDF
                out.append(
                    (
                        tag,
                        f"{tag} {owner!r}",
                        lambda m=mesh: m.get("filename"),
                        lambda url, m=mesh: m.set("filename", url),
                    )
                )
            elif mesh.find("uri") is not None:  # SDFormat
                uri = mesh.find("uri")
                out.append(
                    (
                        tag,
                        f"{tag} {owner!r}",
                        lambda u=uri: (u.text or "").strip(),
                        lambda url, u=uri: setattr(u, "text", url),
                    )
                )
    return out


def prepare(path, root, packages, expanded):
    """The text to give Drake for the model at ``path`` (parsed as ``root``), or None
    when Drake may read the file itself.

    Every mesh is resolved (an unknown package or a missing file is a one-line error
    naming it whole); a mesh Drake cannot use is replaced by its cached OBJ; when anything
    is replaced, or the text came from xacro (``expanded``), every mesh URL is made an
    absolute ``file://`` URL, so the text means the same from anywhere.
    """
    base_dir = Path(path).parent
    meshes = []
    for role, where, get, put in mesh_elements(root):
        meshes.append((put, resolve_url(get(), packages, base_dir, where), role, where))
    convert = [m for m in meshes if needs_conversion(m[1], m[2])]
    if not convert and not expanded:
        return None
    for put, file, role, where in meshes:
        file = as_obj(file, where) if needs_conversion(file, role) else file
        put(Path(file).as_uri())  # Drake takes only absolute URLs from a string
    return ElementTree.tostring(root, encoding="unicode")
