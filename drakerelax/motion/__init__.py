"""Motion laws s(t) (paper §2, §4.1): one module per law family, registered here by
scenario key.

A new law is one module defining a :class:`~drakerelax.motion.base.MotionLaw` subclass
with its ``kind`` and ``Spec`` (and ``from_spec`` when its spec fields are not exactly
its constructor's arguments), plus one line in :data:`MOTION_LAW_TYPES`; the scenario
schema and builder follow from the registry.
"""

from drakerelax.motion.base import MotionLaw
from drakerelax.motion.minimum_jerk import MinimumJerk
from drakerelax.motion.s_curve import SCurve
from drakerelax.motion.spline import Nodes, SplineLaw, Trapezoidal, nodes_from

#: The motion-law types by their scenario key (``motion_law.<kind>``).
MOTION_LAW_TYPES = {cls.kind: cls for cls in (Trapezoidal, MinimumJerk, Nodes, SCurve)}

__all__ = [
    "MOTION_LAW_TYPES",
    "MinimumJerk",
    "MotionLaw",
    "Nodes",
    "SCurve",
    "SplineLaw",
    "Trapezoidal",
    "nodes_from",
]
