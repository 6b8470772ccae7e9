"""The truncated cone: the paper's C-arm via-volume (DESIGN.md, *The via-volumes*)."""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from drakerelax.errors import DrakeRelaxError, non_negative, positive, unit, vector3
from drakerelax.volumes.base import (
    IK_SLACK,
    TOL_M,
    TOL_RAD,
    Glyph,
    ViaVolume,
    project_disk,
    roll_outside,
)
from drakerelax.volumes.geometry import angle_between, cross3, roll_about_z, rotation_about
from drakerelax.volumes.meshes import shell_sector_mesh


@dataclass
class TruncatedConeSpec:
    """``truncated_cone`` entry of a scenario's path (m, degrees)."""

    apex: list[float] = field(default_factory=list)
    nominal: list[float] = field(default_factory=list)
    distance_tolerance: float = 0.0
    angle_tolerance_deg: float = 0.0
    x_hint: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.0])
    roll_tolerance_deg: float = 0.0


class TruncatedCone(ViaVolume):
    """The paper's C-arm volume: a shell sector around an apex, approach axis on the apex.

    Parameters ``u = (dr, tilt_x, tilt_y[, roll])``: ``dr`` the change of distance to the
    apex, ``(tilt_x, tilt_y)`` the rotation vector (in the basis e1, e2 ⟂ the nominal
    direction; e1 along ``x_hint``) that turns the nominal direction apex→p0 into
    apex→p, so that its norm is exactly the angle ∠(p−a, p0−a); ``roll`` the rotation
    about the approach axis from the frame whose x axis is ``x_hint`` projected ⟂ z
    (present only when ``roll_tolerance_deg`` > 0).
    """

    kind = "truncated_cone"
    Spec = TruncatedConeSpec

    def __init__(
        self,
        apex,
        nominal,
        distance_tolerance,
        angle_tolerance_deg,
        x_hint=(1.0, 0.0, 0.0),
        roll_tolerance_deg=0.0,
    ):
        self.apex = vector3(apex, "truncated_cone.apex")
        self.nominal = vector3(nominal, "truncated_cone.nominal")
        self.distance_tolerance = positive(distance_tolerance, "truncated_cone.distance_tolerance")
        self.angle_tolerance = math.radians(
            positive(angle_tolerance_deg, "truncated_cone.angle_tolerance_deg")
        )
        self.roll_tolerance = math.radians(
            non_negative(roll_tolerance_deg, "truncated_cone.roll_tolerance_deg")
        )
        self.x_hint = unit(vector3(x_hint, "truncated_cone.x_hint"), "truncated_cone.x_hint")
        offset = self.nominal - self.apex
        self.radius = float(np.linalg.norm(offset))
        if self.radius <= self.distance_tolerance:
            raise DrakeRelaxError(
                "truncated_cone: the nominal point must lie farther from the apex "
                f"({self.radius:g} m) than distance_tolerance ({self.distance_tolerance:g} m)"
            )
        if self.angle_tolerance >= math.pi / 2:
            raise DrakeRelaxError("truncated_cone.angle_tolerance_deg: must be below 90")
        self.direction = offset / self.radius
        # The approach axis z = -direction must never come near x_hint, or the roll
        # reference (x_hint projected ⟂ z) would be undefined somewhere in the cone.
        if (
            min(
                angle_between(self.x_hint, self.direction),
                angle_between(self.x_hint, -self.direction),
            )
            <= self.angle_tolerance + 1e-3
        ):
            raise DrakeRelaxError(
                "truncated_cone.x_hint: must not lie within the cone's "
                "angle tolerance of the approach axis"
            )
        e1 = self.x_hint - np.dot(self.x_hint, self.direction) * self.direction
        self._e1 = e1 / np.linalg.norm(e1)
        self._e2 = cross3(self.direction, self._e1)
        self.parameter_names = ["dr", "tilt_x", "tilt_y"]
        lower = [-self.distance_tolerance, -self.angle_tolerance, -self.angle_tolerance]
        if self.roll_tolerance > 0:
            self.parameter_names = self.parameter_names + ["roll"]
            lower.append(-min(self.roll_tolerance, math.pi))
        self.lower = np.array(lower)
        self.upper = -self.lower

    def project(self, u):
        u = np.array(u, float)
        u[0] = np.clip(u[0], self.lower[0], self.upper[0])
        u[3:] = np.clip(u[3:], self.lower[3:], self.upper[3:])
        project_disk(u, 1, 2, self.angle_tolerance)
        return u

    def frame_at(self, p):
        """Rotation R_WG at position p: z towards the apex, x from ``x_hint``, zero roll."""
        z = self.apex - p
        return self.frame_about(z / np.linalg.norm(z))

    def frame_about(self, z):
        """The zero-roll frame about the unit approach axis z: x is ``x_hint`` projected
        onto the plane ⟂ z (DESIGN.md's roll reference)."""
        x = self.x_hint - np.dot(self.x_hint, z) * z
        x = x / np.linalg.norm(x)
        R = np.empty((3, 3))  # the columns x, z × x, z (np.column_stack's bits, faster)
        R[:, 0], R[:, 1], R[:, 2] = x, cross3(z, x), z
        return R

    def pose(self, u):
        u = np.asarray(u, float)
        w = u[1] * self._e1 + u[2] * self._e2
        direction = rotation_about(w) @ self.direction
        p = self.apex + (self.radius + u[0]) * direction
        R = self.frame_at(p)
        if self.num_parameters > 3:
            R = R @ RotationMatrix.MakeZRotation(u[3]).matrix()
        return RigidTransform(RotationMatrix(R), p)

    def why_outside(self, X_WG, tol_m=TOL_M, tol_rad=TOL_RAD):
        p = X_WG.translation()
        R = X_WG.rotation().matrix()
        distance = float(np.linalg.norm(p - self.apex))
        if not (
            self.radius - self.distance_tolerance - tol_m
            <= distance
            <= self.radius + self.distance_tolerance + tol_m
        ):
            return (
                f"distance to apex {distance:.6f} m outside "
                f"[{self.radius - self.distance_tolerance:.6f}, "
                f"{self.radius + self.distance_tolerance:.6f}]"
            )
        tilt = angle_between(p - self.apex, self.direction)
        if tilt > self.angle_tolerance + tol_rad:
            return (
                f"angle from nominal direction {math.degrees(tilt):.4f}° > "
                f"{math.degrees(self.angle_tolerance):.4f}°"
            )
        gaze = angle_between(R[:, 2], self.apex - p)
        if gaze > tol_rad:
            return f"approach axis misses the apex by {math.degrees(gaze):.4f}°"
        if self.roll_tolerance < math.pi:
            roll = roll_about_z(self.frame_about(R[:, 2]), R)
            return roll_outside(roll, self.roll_tolerance, tol_rad)
        return ""

    def add_constraints(self, ik, frame_G, frame_W):
        origin = np.zeros(3)
        _, e_y, e_z = np.eye(3)
        slack_m, slack_rad = IK_SLACK * TOL_M, IK_SLACK * TOL_RAD
        ik.AddPointToPointDistanceConstraint(
            frame_G,
            origin,
            frame_W,
            self.apex,
            self.radius - self.distance_tolerance - slack_m,
            self.radius + self.distance_tolerance + slack_m,
        )
        # Within the angle tolerance of the nominal direction, seen from the apex. (An
        # angle-between-vectors bound from 0 would put cos θ ≤ 1 in the program, active
        # with a zero gradient at the nominal direction; the gaze cone is one-sided.)
        ik.AddGazeTargetConstraint(
            frame_W, self.apex, self.direction, frame_G, origin, self.angle_tolerance + slack_rad
        )
        # The approach axis on the apex.
        ik.AddGazeTargetConstraint(frame_G, origin, e_z, frame_W, self.apex, slack_rad)
        if 0 < self.roll_tolerance < math.pi / 2:
            # With z fixed, y_G · x_hint = -sin(roll) |x_hint ⟂ z|: every member's
            # |roll| is within this band. (A zero roll tolerance would make the band an
            # equality that the target pin already imposes: redundant, and SNOPT then
            # often reports the program infeasible. The pin and the exact membership
            # check after the solve keep the roll.)
            ik.AddAngleBetweenVectorsConstraint(
                frame_W,
                self.x_hint,
                frame_G,
                e_y,
                math.pi / 2 - self.roll_tolerance - slack_rad,
                math.pi / 2 + self.roll_tolerance + slack_rad,
            )

    def describe(self):
        return (
            f"truncated_cone r0={self.radius:.3f} m ±{self.distance_tolerance:g} m, "
            f"{math.degrees(self.angle_tolerance):g}°"
        )

    def glyphs(self, scale):
        vertices, faces = shell_sector_mesh(
            self.apex, self.direction, self.radius, self.distance_tolerance, self.angle_tolerance
        )
        return [
            Glyph("mesh", "shell", "volume", vertices, faces),
            Glyph("target", "apex", "target", self.apex[None, :]),
        ]
