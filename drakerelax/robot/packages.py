"""Where a model's ``package://NAME/...`` URLs and ``$(find NAME)`` lead: Drake's
``PackageMap``, filled in this order (the first to name a package wins):

1. the scenario's ``robot.packages: {name: folder}``;
2. the folders of ``ROS_PACKAGE_PATH`` (Drake's ``PopulateFromRosPackagePath``);
3. the ``package.xml`` files found from the model's folder upward, as a released
   ROS package is laid out (``kuka_kr210_support/urdf/kr210l150.xacro`` beside
   ``kuka_kr210_support/package.xml``);

and ``drakerelax`` itself, for the bundled models.
"""

import os
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from pydrake.multibody.parsing import PackageMap

from drakerelax.errors import ModelError

#: How many folders above the model's the search for package.xml files goes.
MAX_UPWARD = 12


def package_map(model_path=None, packages=None, bundled=None):
    """A ``PackageMap`` for a model file.

    Parameters
    ----------
    model_path : str or Path, optional
        The model file; package.xml files are looked for from its folder upward.
    packages : dict, optional
        ``{name: folder}`` (absolute, or already resolved by the caller).
    bundled : (str, Path), optional
        The name and folder of the bundled models' package.
    """
    found = PackageMap.MakeEmpty()
    for name, folder in (packages or {}).items():
        folder = Path(folder)
        if not folder.is_dir():
            raise ModelError(f"robot.packages.{name}: not a folder: {folder}")
        found.Add(str(name), str(folder.resolve()))
    if os.environ.get("ROS_PACKAGE_PATH"):
        from_environment = PackageMap.MakeEmpty()
        from_environment.PopulateFromRosPackagePath()
        _add_missing(found, from_environment)
    if model_path is not None:
        folder = Path(model_path).resolve().parent
        for _ in range(MAX_UPWARD):
            manifest = folder / "package.xml"
            name = _package_name(manifest) if manifest.is_file() else None
            if name and not found.Contains(name):
                found.Add(name, str(folder))
            if folder.parent == folder:
                break
            folder = folder.parent
    if bundled is not None and not found.Contains(bundled[0]):
        found.Add(bundled[0], str(bundled[1]))
    return found


def _add_missing(target, source):
    for name in source.GetPackageNames():
        if not target.Contains(name):
            target.Add(name, source.GetPath(name))


def _package_name(manifest):
    """The ``<name>`` of a package.xml, or None when it has none (or is not XML)."""
    try:
        name = ElementTree.parse(manifest).getroot().findtext("name")
    except (ElementTree.ParseError, OSError):
        return None
    return name.strip() if name and name.strip() else None


def add_to_parser(parser, packages):
    """Add the packages of ``packages`` (a PackageMap) to a parser's own map, except those
    it already has (Drake's own ``drake`` and ``drake_models``)."""
    _add_missing(parser.package_map(), packages)


def resolve_url(url, packages, base_dir, where):
    """The file a model's URL names: ``package://`` and ``model://`` through ``packages``,
    ``file://`` as it is, anything else relative to ``base_dir``; ModelError (naming the
    URL and the package whole) when it cannot be found."""
    text = str(url).strip()
    for scheme in ("package://", "model://"):
        if text.startswith(scheme):
            name = text[len(scheme) :].split("/", 1)[0]
            if not packages.Contains(name):
                raise ModelError(
                    f"robot.model: {where}: unknown package '{name}' in {text} (give "
                    f"robot.packages: {{{name}: FOLDER}}, or put it on ROS_PACKAGE_PATH)"
                )
            path = Path(packages.GetPath(name)) / text[len(scheme) + len(name) + 1 :]
            break
    else:
        path = Path(text[len("file://") :] if text.startswith("file://") else text)
        if not path.is_absolute():
            path = Path(base_dir) / path
    if not path.is_file():
        raise ModelError(f"robot.model: {where}: file not found: {path}")
    return path.resolve()
