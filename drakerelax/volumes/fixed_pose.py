"""The fixed pose: exactly one pose, the strict path (no freedom)."""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from drakerelax.errors import vector3
from drakerelax.volumes.base import TOL_M, TOL_RAD, ViaVolume


@dataclass
class FixedPoseSpec:
    """``fixed_pose`` entry of a scenario's path (m, degrees)."""

    position: list[float] = field(default_factory=list)
    rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


class FixedPose(ViaVolume):
    """Exactly one pose: the strict path, no freedom."""

    kind = "fixed_pose"
    Spec = FixedPoseSpec

    def __init__(self, position, rpy_deg):
        self.position = vector3(position, "fixed_pose.position")
        self.R0 = RotationMatrix(RollPitchYaw(np.radians(vector3(rpy_deg, "fixed_pose.rpy_deg"))))

    def pose(self, u=None):
        return RigidTransform(self.R0, self.position)

    def why_outside(self, X_WG, tol_m=TOL_M, tol_rad=TOL_RAD):
        distance = float(np.linalg.norm(X_WG.translation() - self.position))
        if distance > tol_m:
            return f"position off by {distance:.6g} m"
        angle = self.R0.inverse().multiply(X_WG.rotation()).ToAngleAxis().angle()
        if angle > tol_rad:
            return f"orientation off by {math.degrees(angle):.6g}°"
        return ""

    def add_constraints(self, ik, frame_G, frame_W):
        # The exact pose itself is what via-point IK pins; nothing looser to add.
        pass
