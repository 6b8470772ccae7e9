"""Via-volumes (paper §3.1): one module per type, registered here by scenario key.

A new type is one module defining a :class:`~drakerelax.volumes.base.ViaVolume`
subclass with its ``kind`` and ``Spec``, plus one line in :data:`VOLUME_TYPES`; the
scenario schema, the builder and the report's scene follow from the registry.
"""

from drakerelax.volumes.base import TOL_M, TOL_RAD, Glyph, ViaVolume
from drakerelax.volumes.fixed_pose import FixedPose
from drakerelax.volumes.pose_ball import PoseBall
from drakerelax.volumes.truncated_cone import TruncatedCone

#: The volume types by their scenario key (``path[i].<kind>``).
VOLUME_TYPES = {cls.kind: cls for cls in (TruncatedCone, PoseBall, FixedPose)}

__all__ = [
    "FixedPose",
    "Glyph",
    "PoseBall",
    "TOL_M",
    "TOL_RAD",
    "TruncatedCone",
    "VOLUME_TYPES",
    "ViaVolume",
]
