"""The pose ball: a ball of positions, a cone of approach axes and a band of roll."""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from drakerelax.errors import DrakeRelaxError, non_negative, vector3
from drakerelax.volumes.base import (
    IK_SLACK,
    TOL_M,
    TOL_RAD,
    Glyph,
    ViaVolume,
    axis_glyphs,
    project_disk,
    roll_outside,
)
from drakerelax.volumes.geometry import (
    angle_between,
    roll_about_z,
    rotation_about,
    smallest_rotation,
    wrap_angle,
)
from drakerelax.volumes.meshes import sphere_mesh

#: Smallest drawn ball radius, in units of the report's glyph scale (a tenth of the
#: tool path's extent, at least 5 cm): 0.2 × scale = 2 % of the extent.
MIN_DRAWN_RADIUS = 0.2


@dataclass
class PoseBallSpec:
    """``pose_ball`` entry of a scenario's path (m, degrees; roll ≥ 180 = free)."""

    position: list[float] = field(default_factory=list)
    rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    radius: float = 0.0
    axis_tolerance_deg: float = 0.0
    roll_tolerance_deg: float = 0.0


class PoseBall(ViaVolume):
    """A ball of positions with a cone of approach axes and a band of roll.

    Parameters ``u = (dx, dy, dz, tilt_x, tilt_y, roll)``: the position offset in world
    coordinates (in the ball of radius ρ), the rotation vector (in R0's x-y plane)
    of the smallest rotation taking R0·e_z to R·e_z, and the roll about z relative to
    that, so ``R = rot(tilt) · R0 · Rz(roll)``. A roll tolerance ≥ 180° leaves roll free.
    """

    kind = "pose_ball"
    Spec = PoseBallSpec
    parameter_names = ["dx", "dy", "dz", "tilt_x", "tilt_y", "roll"]

    def __init__(self, position, rpy_deg, radius, axis_tolerance_deg=0.0, roll_tolerance_deg=0.0):
        self.position = vector3(position, "pose_ball.position")
        self.R0 = RotationMatrix(
            RollPitchYaw(np.radians(vector3(rpy_deg, "pose_ball.rpy_deg")))
        ).matrix()
        self.radius = non_negative(radius, "pose_ball.radius")
        self.axis_tolerance = math.radians(
            non_negative(axis_tolerance_deg, "pose_ball.axis_tolerance_deg")
        )
        if self.axis_tolerance >= math.pi / 2:
            raise DrakeRelaxError("pose_ball.axis_tolerance_deg: must be below 90")
        self.roll_tolerance = math.radians(
            non_negative(roll_tolerance_deg, "pose_ball.roll_tolerance_deg")
        )
        self.roll_free = self.roll_tolerance >= math.pi
        roll = math.pi if self.roll_free else self.roll_tolerance
        self.upper = np.array([self.radius] * 3 + [self.axis_tolerance] * 2 + [roll])
        self.lower = -self.upper

    def project(self, u):
        u = np.array(u, float)
        u[5] = wrap_angle(u[5]) if self.roll_free else np.clip(u[5], self.lower[5], self.upper[5])
        norm = np.linalg.norm(u[:3])
        if norm > self.radius:
            u[:3] *= self.radius / norm if norm > 0 else 0.0
        project_disk(u, 3, 4, self.axis_tolerance)
        return u

    def pose(self, u):
        u = np.asarray(u, float)
        w = u[3] * self.R0[:, 0] + u[4] * self.R0[:, 1]
        R = rotation_about(w) @ self.R0 @ RotationMatrix.MakeZRotation(u[5]).matrix()
        return RigidTransform(RotationMatrix(R), self.position + u[:3])

    def why_outside(self, X_WG, tol_m=TOL_M, tol_rad=TOL_RAD):
        p = X_WG.translation()
        R = X_WG.rotation().matrix()
        distance = float(np.linalg.norm(p - self.position))
        if distance > self.radius + tol_m:
            return f"distance from centre {distance:.6f} m > radius {self.radius:.6f} m"
        tilt = angle_between(R[:, 2], self.R0[:, 2])
        if tilt > self.axis_tolerance + tol_rad:
            return (
                f"approach axis tilted {math.degrees(tilt):.4f}° > "
                f"{math.degrees(self.axis_tolerance):.4f}°"
            )
        if not self.roll_free:
            R_reference = smallest_rotation(self.R0[:, 2], R[:, 2]) @ self.R0
            roll = roll_about_z(R_reference, R)
            return roll_outside(roll, self.roll_tolerance, tol_rad)
        return ""

    def add_constraints(self, ik, frame_G, frame_W):
        slack_m = IK_SLACK * TOL_M
        # The box around the ball: a distance bound from 0 would be a squared distance
        # ≥ 0, active with a zero gradient at the centre.
        half = np.full(3, self.radius + slack_m)
        ik.AddPositionConstraint(
            frame_G, np.zeros(3), frame_W, self.position - half, self.position + half
        )
        # The approach axis within the cone: the world point c = p0 + L·z0 seen from
        # G has z coordinate z_G·(p0 − p) + L z_G·z0 ≥ L cos α − ρ for every member.
        # One-sided, so it is not degenerate at zero tilt as an angle bound from 0 is.
        lever = 1.0
        ik.AddPositionConstraint(
            frame_W,
            self.position + lever * self.R0[:, 2],
            frame_G,
            np.array(
                [-np.inf, -np.inf, lever * math.cos(self.axis_tolerance) - self.radius - slack_m]
            ),
            np.full(3, np.inf),
        )

    def describe(self):
        return f"pose_ball ρ={self.radius:g} m, {math.degrees(self.axis_tolerance):g}°"

    def glyphs(self, scale):
        """The ball (drawn at least ``MIN_DRAWN_RADIUS × scale``, so that a 3 mm ball stays
        visible in a metre-sized scene: a drawing minimum, not the volume) and the cone
        of admitted approach axes."""
        glyphs = axis_glyphs(self.position, self.R0[:, 2], self.axis_tolerance, 0.5 * scale)
        if self.radius > 0:
            radius = max(self.radius, MIN_DRAWN_RADIUS * scale)
            vertices, faces = sphere_mesh(self.position, radius)
            glyphs.insert(0, Glyph("mesh", "ball", "ball", vertices, faces))
        return glyphs
