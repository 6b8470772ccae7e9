"""Where models come from: the bundled models (``package://drakerelax/...``), user files,
and the one parser set-up that loads either into a plant.

The robot and the report both load models through :func:`add_model`, so a model URL
means the same thing everywhere.
"""

import math
import xml.etree.ElementTree as ElementTree
from importlib import resources
from pathlib import Path

from pydrake.multibody.parsing import Parser

from drakerelax.errors import ModelError
from drakerelax.limits import MAX_MAGNITUDE, MAX_MODEL_BYTES, one_line, quote
from drakerelax.robot.confinement import check_references, package_file, package_root
from drakerelax.robot.model_files import expand_xacro, is_xacro, prepare
from drakerelax.robot.packages import add_to_parser, package_map

PACKAGE_NAME = "drakerelax"
#: The model formats Drake's parser reads (URDF, SDFormat; .xml for either or MJCF), and
#: xacro, expanded to URDF first (:mod:`drakerelax.robot.model_files`).
MODEL_SUFFIXES = (".urdf", ".sdf", ".xml", ".xacro")
#: URDF attributes and SDFormat elements that hold numbers: each must be finite and
#: within MAX_MAGNITUDE before Drake sees the file (Drake asserts, or overflows, on
#: ``xyz="1e308 -1e308 nan"``).
_NUMERIC_ATTRIBUTES = {
    "xyz", "rpy", "lower", "upper", "velocity", "effort", "size", "radius",
    "length", "ixx", "ixy", "ixz", "iyy", "iyz", "izz", "damping", "friction", "scale",
    "multiplier", "offset",
}  # fmt: skip
_NUMERIC_ELEMENTS = {
    "pose", "xyz", "lower", "upper", "velocity", "effort", "mass", "ixx", "ixy", "ixz",
    "iyy", "iyz", "izz", "damping", "friction", "size", "radius", "length", "scale",
}  # fmt: skip
#: Numbers that must not be negative: Drake aborts the process (a C++ assertion, not an
#: exception) on a negative velocity limit, for one.
_NON_NEGATIVE = {
    "velocity", "effort", "damping", "friction", "size", "radius", "length", "ixx", "iyy",
    "izz", "mass", "value",
}  # fmt: skip


def models_dir():
    """The folder of bundled models and scenarios: the package ``drakerelax.models``."""
    return Path(str(resources.files("drakerelax.models")))


def resolve_model(model, relative_to=None, key="robot.model"):
    """Return a ``package://`` URL as it is, or an existing file path as an absolute path.

    A relative path is taken relative to ``relative_to`` (the scenario file's folder);
    messages name ``key``.
    """
    model = str(model)
    shown = quote(model)
    if not model.lower().endswith(MODEL_SUFFIXES):
        raise ModelError(
            f"{key}: {shown}: not a model file (accepted: {', '.join(MODEL_SUFFIXES)})"
        )
    if model.startswith("package://"):
        return model
    try:
        path = Path(model).expanduser()
        if not path.is_absolute() and relative_to is not None:
            path = Path(relative_to) / path
        found = path.is_file()
        if found:
            size = path.stat().st_size
            resolved = str(path.resolve())
    except (OSError, ValueError, RuntimeError) as error:  # too long, NUL byte, a loop
        reason = getattr(error, "strerror", None) or one_line(error, 80)
        raise ModelError(f"{key}: {shown}: cannot open: {reason}") from None
    if not found:
        raise ModelError(f"{key}: file not found: {quote(str(path), 300)[1:-1]}")
    if size > MAX_MODEL_BYTES:
        raise ModelError(
            f"{key}: {shown}: {size:,} bytes; model files are limited to {MAX_MODEL_BYTES:,} bytes"
        )
    return resolved


def check_model_file(path, text=None, package_map=None, package_root=None):
    """Raise ModelError unless the model file (or ``text``, its expansion) is well-formed
    XML whose numbers are finite and bounded, with lower ≤ upper in every joint limit, and
    whose meshes lie inside their package or the model's folder
    (:mod:`drakerelax.robot.confinement`); return its root element.

    The message names the file and the element, never the file's contents.
    """
    name = quote(Path(path).name)
    try:
        root = (
            ElementTree.fromstring(text) if text is not None else ElementTree.parse(path).getroot()
        )
    except ElementTree.ParseError as error:
        line, column = error.position
        raise ModelError(
            f"robot.model: {name}: not well-formed XML (line {line}, column {column})"
        ) from None
    except OSError as error:
        raise ModelError(f"robot.model: {name}: cannot read: {error.strerror}") from None
    for parent in root.iter():
        for element in list(parent):
            _check_element(element, parent, name)
    check_references(root, path, package_map, package_root)
    return root


def _check_element(element, parent, name):
    tag = element.tag if isinstance(element.tag, str) else "?"
    owner = parent.get("name")
    where = f"<{quote(tag, 40)[1:-1]}> of {quote(parent.tag, 40)[1:-1]}" + (
        f" {quote(owner, 60)}" if owner is not None else ""
    )
    attributes = _NUMERIC_ATTRIBUTES | ({"value"} if tag == "mass" else set())
    for attribute in attributes.intersection(element.attrib):
        values = _numbers(element.attrib[attribute], f"robot.model: {name}: {where}: {attribute}")
        if attribute in ("xyz", "rpy") and len(values) != 3:
            raise ModelError(f"robot.model: {name}: {where}: {attribute} needs 3 numbers")
        if attribute in _NON_NEGATIVE and any(v < 0 for v in values):
            raise ModelError(f"robot.model: {name}: {where}: {attribute} must not be negative")
    if tag in _NUMERIC_ELEMENTS and element.text is not None and not len(element):
        values = _numbers(element.text, f"robot.model: {name}: {where}")
        if tag in _NON_NEGATIVE and any(v < 0 for v in values):
            raise ModelError(f"robot.model: {name}: {where}: must not be negative")
    if tag == "limit":
        lower = element.get("lower", element.findtext("lower"))
        upper = element.get("upper", element.findtext("upper"))
        if lower is not None and upper is not None:
            (low,), (high,) = _numbers(lower, "lower"), _numbers(upper, "upper")
            if low > high:
                raise ModelError(f"robot.model: {name}: {where}: lower limit above the upper")


def _numbers(text, where):
    try:
        values = [float(token) for token in str(text).split()]
    except ValueError:
        raise ModelError(f"{where}: expected numbers") from None
    if not all(math.isfinite(v) and abs(v) <= MAX_MAGNITUDE for v in values):
        raise ModelError(f"{where}: numbers must be finite and within ±{MAX_MAGNITUDE:g}")
    return values


def add_model(plant, model, prefix="", packages=None, xacro_args=None):
    """Parse ``model`` (a resolved path or ``package://`` URL) into ``plant``.

    Parameters
    ----------
    plant : MultibodyPlant
        Not yet finalised.
    model : str
        As returned by :func:`resolve_model`.
    prefix : str
        Scopes the model's names, so that several copies can share one plant.
    packages : dict, optional
        ``{package_name: folder}`` (absolute folders), looked up before
        ``ROS_PACKAGE_PATH`` and the package.xml files above the model
        (:func:`drakerelax.robot.packages.package_map`).
    xacro_args : dict, optional
        The ``<xacro:arg>`` values of a ``.xacro`` model.

    Returns
    -------
    list of ModelInstanceIndex
    """
    parser = Parser(plant, prefix) if prefix else Parser(plant)
    path = None if model.startswith("package://") else model  # resolved once the map is
    found = package_map(path, packages, (PACKAGE_NAME, models_dir()))
    add_to_parser(parser, found)
    try:
        home = None
        if path is None:  # a package:// URL: confined to its package, its size bounded
            path = package_file(parser.package_map(), model)
            home = package_root(parser.package_map(), model)
        text = expand_xacro(path, parser.package_map(), xacro_args) if is_xacro(path) else None
        root = check_model_file(path, text, parser.package_map(), home)
        prepared = prepare(path, root, parser.package_map(), expanded=text is not None)
        if prepared is not None:
            kind = "sdf" if root.tag == "sdf" else "urdf"
            return parser.AddModelsFromString(prepared, kind)
        if model.startswith("package://"):
            return parser.AddModels(url=model)
        return parser.AddModels(file_name=model)
    except ModelError:
        raise
    except (RuntimeError, ValueError) as error:  # Drake's parser: std::invalid_argument too
        first_line = str(error).strip().splitlines()[0] if str(error).strip() else ""
        raise ModelError(
            f"robot.model: cannot load {quote(model, 300)}: {one_line(first_line, 300)}"
        ) from None
