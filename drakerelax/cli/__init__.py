"""The ``drakerelax`` command (:func:`main`; one module per subcommand)."""

from drakerelax.cli import startup  # noqa: F401  first: Ctrl-C during these imports exits quietly
from drakerelax.cli.main import main

__all__ = ["main"]
