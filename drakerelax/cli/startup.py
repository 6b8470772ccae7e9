"""Ctrl-C while the ``drakerelax`` command imports its modules (a second or two: Drake,
scipy) ends it with exit code 130 and no traceback.

Installed only when the process is the command (``drakerelax`` or ``python -m``), and
only until the package's imports are done: a library user's interpreter keeps its own
excepthook.
"""

import os
import sys

_previous = sys.excepthook


def _quiet_interrupt(kind, value, traceback):
    sys.excepthook = _previous
    if issubclass(kind, KeyboardInterrupt) and not hasattr(sys, "ps1"):
        os._exit(130)
    _previous(kind, value, traceback)


def imports_done():
    """Restore the previous excepthook (the package is imported)."""
    if sys.excepthook is _quiet_interrupt:
        sys.excepthook = _previous


if os.path.basename(sys.argv[0] if sys.argv else "") in ("drakerelax", "-m"):
    sys.excepthook = _quiet_interrupt
