"""Meshes in the formats Drake reads: a vendor's STL or COLLADA (.dae) file converted
(trimesh) to Wavefront OBJ, once, in the user's cache folder, named by the content hash
of the source, so an edited mesh is converted again and an unchanged one never is.

Drake 1.51 takes .obj, .vtk and .gltf for collision geometry (its proximity queries use
the mesh's convex hull) and .obj, .gltf and .dae for drawing in Meshcat; so collision
meshes in .stl or .dae and visual meshes in .stl are converted. The cache folder is
``platformdirs.user_cache_dir("drakerelax")/meshes``, or ``$DRAKERELAX_CACHE_DIR/meshes``.
"""

import hashlib
import math
import os
import tempfile
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np

from drakerelax.errors import ModelError

#: Mesh formats Drake's proximity geometry reads (anything else is converted to .obj).
COLLISION_SUFFIXES = (".obj", ".vtk", ".gltf")
#: Mesh formats Drake's Meshcat draws.
VISUAL_SUFFIXES = (".obj", ".gltf", ".dae")
#: Formats this module converts.
CONVERTIBLE = (".stl", ".dae")
#: The environment variable that moves the cache (tests point it at a temporary folder).
CACHE_ENV = "DRAKERELAX_CACHE_DIR"
#: A converted file's name carries this version: a change of the conversion renews them.
_VERSION = "1"


def cache_dir():
    """The cache folder of drakerelax (created on first use)."""
    root = os.environ.get(CACHE_ENV)
    if not root:
        import platformdirs

        root = platformdirs.user_cache_dir("drakerelax")
    return Path(root)


def needs_conversion(path, role):
    """Whether a mesh file of ``role`` ("collision" or "visual") must be converted."""
    suffix = Path(path).suffix.lower()
    keep = COLLISION_SUFFIXES if role == "collision" else VISUAL_SUFFIXES
    return suffix not in keep and suffix in CONVERTIBLE


def as_obj(path, where):
    """The cached OBJ of the mesh file ``path`` (converted on first use)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise ModelError(f"robot.model: {where}: cannot read {path}: {error.strerror}") from None
    digest = hashlib.sha256(data).hexdigest()[:32]
    target = cache_dir() / "meshes" / f"{digest}-{_VERSION}.obj"
    if target.is_file():
        return target
    text = _obj_text(path, data, where)
    target.parent.mkdir(parents=True, exist_ok=True)
    # Written under a temporary name and renamed: a reader never sees half a mesh, and
    # two processes converting the same mesh write the same bytes.
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=".", suffix=".tmp")
    with os.fdopen(handle, "w") as stream:
        stream.write(text)
    os.replace(temporary, target)
    return target


def _obj_text(path, data, where):
    import trimesh

    suffix = path.suffix.lower()
    try:
        if suffix == ".dae":
            loaded = trimesh.load(path, file_type="dae", force="mesh")
            loaded.apply_transform(_collada_to_z_up(data))
        else:
            loaded = trimesh.load(path, file_type=suffix[1:], force="mesh")
    except Exception as error:  # trimesh raises many kinds on a broken file
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise ModelError(f"robot.model: {where}: cannot read the mesh {path}: {first}") from None
    vertices = np.asarray(loaded.vertices, float)
    if len(loaded.faces) == 0 or not np.all(np.isfinite(vertices)):
        raise ModelError(f"robot.model: {where}: the mesh {path} has no finite triangles")
    return trimesh.exchange.obj.export_obj(loaded, include_normals=False, include_texture=False)


def _collada_to_z_up(data):
    """The transform that COLLADA's ``<unit meter>`` and ``<up_axis>`` ask for, which
    trimesh records but does not apply (Meshcat's loader applies both, so the converted
    collision mesh lands where the drawn one does)."""
    scale, up = 1.0, "Y_UP"
    try:
        root = ElementTree.fromstring(data)
    except ElementTree.ParseError:
        return np.eye(4)
    for element in root.iter():
        tag = element.tag.rsplit("}", 1)[-1]
        if tag == "unit" and element.get("meter"):
            try:
                scale = float(element.get("meter"))
            except ValueError:
                pass
        elif tag == "up_axis" and element.text:
            up = element.text.strip()
    if not (math.isfinite(scale) and scale > 0):
        scale = 1.0
    rotation = np.eye(4)
    if up == "Y_UP":  # y becomes z: +90° about x
        rotation[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    elif up == "X_UP":  # x becomes z: -90° about y
        rotation[:3, :3] = [[0, 0, -1], [0, 1, 0], [1, 0, 0]]
    return rotation @ np.diag([scale, scale, scale, 1.0])
