"""Where models come from: the bundled models (``package://drakerelax/...``), user files,
and the one parser set-up that loads either into a plant.

The robot and the report both load models through :func:`add_model`, so a model URL
means the same thing everywhere.
"""

from importlib import resources
from pathlib import Path

from pydrake.multibody.parsing import Parser

from drakerelax.errors import ModelError

PACKAGE_NAME = "drakerelax"


def models_dir():
    """The folder of bundled models and scenarios: the package ``drakerelax.models``."""
    return Path(str(resources.files("drakerelax.models")))


def resolve_model(model, relative_to=None):
    """Return a ``package://`` URL as it is, or an existing file path as an absolute path.

    A relative path is taken relative to ``relative_to`` (the scenario file's folder).
    """
    model = str(model)
    if model.startswith("package://"):
        return model
    path = Path(model).expanduser()
    if not path.is_absolute() and relative_to is not None:
        path = Path(relative_to) / path
    if not path.is_file():
        raise ModelError(f"robot.model: file not found: {path}")
    return str(path.resolve())


def add_model(plant, model, prefix=""):
    """Parse ``model`` (a resolved path or ``package://`` URL) into ``plant``.

    Parameters
    ----------
    plant : MultibodyPlant
        Not yet finalised.
    model : str
        As returned by :func:`resolve_model`.
    prefix : str
        Scopes the model's names, so that several copies can share one plant.

    Returns
    -------
    list of ModelInstanceIndex
    """
    parser = Parser(plant, prefix) if prefix else Parser(plant)
    parser.package_map().Add(PACKAGE_NAME, str(models_dir()))
    try:
        if model.startswith("package://"):
            return parser.AddModels(url=model)
        return parser.AddModels(file_name=model)
    except RuntimeError as error:
        first_line = str(error).strip().splitlines()[0] if str(error).strip() else ""
        raise ModelError(f"robot.model: cannot load {model}: {first_line}") from None
