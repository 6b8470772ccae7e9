"""Search methods over the via-volume parameters (and the motion law): one module per
method, registered in :data:`~drakerelax.search.driver.METHODS`, behind one
:func:`optimize`."""

from drakerelax.search.core import Run, Stop
from drakerelax.search.driver import DEFAULT_METHOD, METHODS, optimize
from drakerelax.search.motion_law import optimize_motion_law
from drakerelax.search.rubber_band import RubberBandSettings, rubber_band

__all__ = [
    "DEFAULT_METHOD",
    "METHODS",
    "RubberBandSettings",
    "Run",
    "Stop",
    "optimize",
    "optimize_motion_law",
    "rubber_band",
]
