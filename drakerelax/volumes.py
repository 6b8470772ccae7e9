"""Via-volumes: the sets of tool poses X_WG admitted at each via-point (paper §3.1).

Each volume has a nominal pose, a bounded parameter vector ``u`` (the pattern-search
coordinates, ``u = 0`` is the nominal pose), the map ``pose(u) -> X_WG``,
``contains(X_WG)`` and ``add_constraints(ik, ...)``, which adds to a Drake
``InverseKinematics`` program the constraints every member satisfies. The exact
membership semantics are those of DESIGN.md. Adding a type means adding one class here
and one line in :data:`VOLUME_TYPES`.

The tool's approach axis is +z of G. Angles are between unit vectors.
"""

import math

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from drakerelax.errors import DrakeRelaxError

#: Membership tolerances (DESIGN.md): position in m, angles in rad.
TOL_M = 1e-5
TOL_RAD = 1e-4
#: The IK constraints of a volume are its bounds widened by this fraction of the
#: membership tolerance. Via-point IK also pins the target pose, which lies inside the
#: volume, often on its boundary: a bound that were exactly tight there would repeat the
#: pin as a second, redundant active constraint, and SNOPT fails on such degenerate
#: programs. The solution is still checked against the exact bounds.
_IK_SLACK = 0.5


def angle_between(a, b):
    """Angle in [0, π] between two vectors; accurate near 0 and π (atan2 form)."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    return math.atan2(np.linalg.norm(np.cross(a, b)), float(np.dot(a, b)))


def rotation_about(w):
    """Rotation matrix exp([w]×) of the rotation vector ``w`` (axis · angle)."""
    angle = float(np.linalg.norm(w))
    if angle < 1e-15:
        return np.eye(3)
    return RotationMatrix(_angle_axis(angle, np.asarray(w) / angle)).matrix()


def _angle_axis(angle, axis):
    from pydrake.common.eigen_geometry import AngleAxis
    return AngleAxis(angle, axis)


def smallest_rotation(a, b):
    """Matrix of the smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    axis = np.cross(a, b)
    norm = np.linalg.norm(axis)
    angle = angle_between(a, b)
    if norm < 1e-12:
        if angle < 1.0:
            return np.eye(3)
        # Antiparallel: any half-turn about an axis ⟂ a will do.
        perpendicular = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(perpendicular) < 1e-6:
            perpendicular = np.cross(a, [0.0, 1.0, 0.0])
        return rotation_about(math.pi * perpendicular / np.linalg.norm(perpendicular))
    return rotation_about(angle * axis / norm)


def roll_about_z(R_reference, R):
    """Angle of the rotation R_referenceᵀ R about z, for two frames sharing their z axis."""
    R_rel = np.asarray(R_reference).T @ np.asarray(R)
    return math.atan2(R_rel[1, 0], R_rel[0, 0])


def wrap_angle(angle):
    """Angle wrapped to [-π, π)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _project_disk(u, i, j, radius):
    """Scale the pair (u[i], u[j]) back onto the disk of the given radius."""
    norm = math.hypot(u[i], u[j])
    if norm > radius:
        scale = radius / norm if norm > 0 else 0.0
        u[i] *= scale
        u[j] *= scale


def _unit(v, what):
    v = np.asarray(v, float)
    norm = np.linalg.norm(v)
    if not np.isfinite(norm) or norm < 1e-12:
        raise DrakeRelaxError(f"{what}: must be a non-zero vector")
    return v / norm


def _vector3(v, what):
    v = np.asarray(v, float).reshape(-1)
    if v.size != 3 or not np.all(np.isfinite(v)):
        raise DrakeRelaxError(f"{what}: expected 3 finite numbers")
    return v


def _non_negative(value, what):
    if not (np.isfinite(value) and value >= 0):
        raise DrakeRelaxError(f"{what}: must be non-negative, got {value}")
    return float(value)


def _positive(value, what):
    if not (np.isfinite(value) and value > 0):
        raise DrakeRelaxError(f"{what}: must be positive, got {value}")
    return float(value)


class ViaVolume:
    """Base class of the via-volume types.

    Attributes
    ----------
    lower, upper : ndarray
        Per-coordinate bounds of ``u``; a coordinate with ``lower == upper`` is fixed.
    parameter_names : list of str
    """

    kind = ""
    parameter_names = []
    lower = np.zeros(0)
    upper = np.zeros(0)

    @property
    def num_parameters(self):
        return len(self.lower)

    @property
    def nominal_parameters(self):
        return np.zeros(self.num_parameters)

    @property
    def nominal_pose(self):
        return self.pose(self.nominal_parameters)

    def project(self, u):
        """The point of the parameter set nearest to ``u`` (a copy)."""
        return np.clip(np.asarray(u, float), self.lower, self.upper)

    def pose(self, u):
        raise NotImplementedError

    def contains(self, X_WG, tol_m=TOL_M, tol_rad=TOL_RAD):
        return not self.why_outside(X_WG, tol_m, tol_rad)

    def why_outside(self, X_WG, tol_m=TOL_M, tol_rad=TOL_RAD):
        """Words saying which bound ``X_WG`` breaks, or "" when it is inside."""
        raise NotImplementedError

    def add_constraints(self, ik, frame_G, frame_W):
        """Add to ``ik`` the constraints that every member of the volume satisfies."""
        raise NotImplementedError

    def describe(self):
        return self.kind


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

    def __init__(self, apex, nominal, distance_tolerance, angle_tolerance_deg,
                 x_hint=(1.0, 0.0, 0.0), roll_tolerance_deg=0.0):
        self.apex = _vector3(apex, "truncated_cone.apex")
        self.nominal = _vector3(nominal, "truncated_cone.nominal")
        self.distance_tolerance = _positive(distance_tolerance,
                                            "truncated_cone.distance_tolerance")
        self.angle_tolerance = math.radians(_positive(angle_tolerance_deg,
                                                      "truncated_cone.angle_tolerance_deg"))
        self.roll_tolerance = math.radians(_non_negative(roll_tolerance_deg,
                                                         "truncated_cone.roll_tolerance_deg"))
        self.x_hint = _unit(_vector3(x_hint, "truncated_cone.x_hint"), "truncated_cone.x_hint")
        offset = self.nominal - self.apex
        self.radius = float(np.linalg.norm(offset))
        if self.radius <= self.distance_tolerance:
            raise DrakeRelaxError(
                "truncated_cone: the nominal point must lie farther from the apex "
                f"({self.radius:g} m) than distance_tolerance ({self.distance_tolerance:g} m)")
        if self.angle_tolerance >= math.pi / 2:
            raise DrakeRelaxError("truncated_cone.angle_tolerance_deg: must be below 90")
        self.direction = offset / self.radius
        # The approach axis z = -direction must never come near x_hint, or the roll
        # reference (x_hint projected ⟂ z) would be undefined somewhere in the cone.
        if min(angle_between(self.x_hint, self.direction),
               angle_between(self.x_hint, -self.direction)) <= self.angle_tolerance + 1e-3:
            raise DrakeRelaxError("truncated_cone.x_hint: must not lie within the cone's "
                                  "angle tolerance of the approach axis")
        e1 = self.x_hint - np.dot(self.x_hint, self.direction) * self.direction
        self._e1 = e1 / np.linalg.norm(e1)
        self._e2 = np.cross(self.direction, self._e1)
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
        _project_disk(u, 1, 2, self.angle_tolerance)
        return u

    def frame_at(self, p):
        """Rotation R_WG at position p: z towards the apex, x from ``x_hint``, zero roll."""
        z = self.apex - p
        z = z / np.linalg.norm(z)
        x = self.x_hint - np.dot(self.x_hint, z) * z
        x = x / np.linalg.norm(x)
        return np.column_stack([x, np.cross(z, x), z])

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
        if not (self.radius - self.distance_tolerance - tol_m <= distance
                <= self.radius + self.distance_tolerance + tol_m):
            return (f"distance to apex {distance:.6f} m outside "
                    f"[{self.radius - self.distance_tolerance:.6f}, "
                    f"{self.radius + self.distance_tolerance:.6f}]")
        tilt = angle_between(p - self.apex, self.direction)
        if tilt > self.angle_tolerance + tol_rad:
            return (f"angle from nominal direction {math.degrees(tilt):.4f}° > "
                    f"{math.degrees(self.angle_tolerance):.4f}°")
        gaze = angle_between(R[:, 2], self.apex - p)
        if gaze > tol_rad:
            return f"approach axis misses the apex by {math.degrees(gaze):.4f}°"
        if self.roll_tolerance < math.pi:
            roll = roll_about_z(self.frame_at(p), R)
            if abs(roll) > self.roll_tolerance + tol_rad:
                return (f"roll {math.degrees(roll):.4f}° beyond ±"
                        f"{math.degrees(self.roll_tolerance):.4f}°")
        return ""

    def add_constraints(self, ik, frame_G, frame_W):
        origin = np.zeros(3)
        _, e_y, e_z = np.eye(3)
        slack_m, slack_rad = _IK_SLACK * TOL_M, _IK_SLACK * TOL_RAD
        ik.AddPointToPointDistanceConstraint(
            frame_G, origin, frame_W, self.apex,
            self.radius - self.distance_tolerance - slack_m,
            self.radius + self.distance_tolerance + slack_m)
        # Within the angle tolerance of the nominal direction, seen from the apex. (An
        # angle-between-vectors bound from 0 would put cos θ ≤ 1 in the program, active
        # with a zero gradient at the nominal direction; the gaze cone is one-sided.)
        ik.AddGazeTargetConstraint(frame_W, self.apex, self.direction, frame_G, origin,
                                   self.angle_tolerance + slack_rad)
        # The approach axis on the apex.
        ik.AddGazeTargetConstraint(frame_G, origin, e_z, frame_W, self.apex, slack_rad)
        if 0 < self.roll_tolerance < math.pi / 2:
            # With z fixed, y_G · x_hint = -sin(roll) |x_hint ⟂ z|: every member's
            # |roll| is within this band. (A zero roll tolerance would make the band an
            # equality that the target pin already imposes: redundant, and SNOPT then
            # often reports the program infeasible. The pin and the exact membership
            # check after the solve keep the roll.)
            ik.AddAngleBetweenVectorsConstraint(
                frame_W, self.x_hint, frame_G, e_y,
                math.pi / 2 - self.roll_tolerance - slack_rad,
                math.pi / 2 + self.roll_tolerance + slack_rad)

    def describe(self):
        return (f"truncated_cone r0={self.radius:.3f} m ±{self.distance_tolerance:g} m, "
                f"{math.degrees(self.angle_tolerance):g}°")


class PoseBall(ViaVolume):
    """A ball of positions with a cone of approach axes and a band of roll.

    Parameters ``u = (dx, dy, dz, tilt_x, tilt_y, roll)``: the position offset in world
    coordinates (in the ball of radius ρ), the rotation vector (in R0's x-y plane)
    of the smallest rotation taking R0·e_z to R·e_z, and the roll about z relative to
    that, so ``R = rot(tilt) · R0 · Rz(roll)``. A roll tolerance ≥ 180° leaves roll free.
    """

    kind = "pose_ball"
    parameter_names = ["dx", "dy", "dz", "tilt_x", "tilt_y", "roll"]

    def __init__(self, position, rpy_deg, radius, axis_tolerance_deg=0.0,
                 roll_tolerance_deg=0.0):
        self.position = _vector3(position, "pose_ball.position")
        self.R0 = RotationMatrix(RollPitchYaw(np.radians(_vector3(rpy_deg,
                                                                  "pose_ball.rpy_deg")))).matrix()
        self.radius = _non_negative(radius, "pose_ball.radius")
        self.axis_tolerance = math.radians(_non_negative(axis_tolerance_deg,
                                                         "pose_ball.axis_tolerance_deg"))
        if self.axis_tolerance >= math.pi / 2:
            raise DrakeRelaxError("pose_ball.axis_tolerance_deg: must be below 90")
        self.roll_tolerance = math.radians(_non_negative(roll_tolerance_deg,
                                                         "pose_ball.roll_tolerance_deg"))
        self.roll_free = self.roll_tolerance >= math.pi
        roll = math.pi if self.roll_free else self.roll_tolerance
        self.upper = np.array([self.radius] * 3 + [self.axis_tolerance] * 2 + [roll])
        self.lower = -self.upper

    def project(self, u):
        u = np.array(u, float)
        u[5] = wrap_angle(u[5]) if self.roll_free else np.clip(u[5], self.lower[5],
                                                                self.upper[5])
        norm = np.linalg.norm(u[:3])
        if norm > self.radius:
            u[:3] *= self.radius / norm if norm > 0 else 0.0
        _project_disk(u, 3, 4, self.axis_tolerance)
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
            return (f"approach axis tilted {math.degrees(tilt):.4f}° > "
                    f"{math.degrees(self.axis_tolerance):.4f}°")
        if not self.roll_free:
            R_reference = smallest_rotation(self.R0[:, 2], R[:, 2]) @ self.R0
            roll = roll_about_z(R_reference, R)
            if abs(roll) > self.roll_tolerance + tol_rad:
                return (f"roll {math.degrees(roll):.4f}° beyond ±"
                        f"{math.degrees(self.roll_tolerance):.4f}°")
        return ""

    def add_constraints(self, ik, frame_G, frame_W):
        slack_m = _IK_SLACK * TOL_M
        # The box around the ball: a distance bound from 0 would be a squared distance
        # ≥ 0, active with a zero gradient at the centre.
        half = np.full(3, self.radius + slack_m)
        ik.AddPositionConstraint(frame_G, np.zeros(3), frame_W, self.position - half,
                                 self.position + half)
        # The approach axis within the cone: the world point c = p0 + L·z0 seen from
        # G has z coordinate z_G·(p0 − p) + L z_G·z0 ≥ L cos α − ρ for every member.
        # One-sided, so it is not degenerate at zero tilt as an angle bound from 0 is.
        lever = 1.0
        ik.AddPositionConstraint(
            frame_W, self.position + lever * self.R0[:, 2], frame_G,
            np.array([-np.inf, -np.inf,
                      lever * math.cos(self.axis_tolerance) - self.radius - slack_m]),
            np.full(3, np.inf))

    def describe(self):
        return f"pose_ball ρ={self.radius:g} m, {math.degrees(self.axis_tolerance):g}°"


class FixedPose(ViaVolume):
    """Exactly one pose: the strict path, no freedom."""

    kind = "fixed_pose"

    def __init__(self, position, rpy_deg):
        self.position = _vector3(position, "fixed_pose.position")
        self.R0 = RotationMatrix(RollPitchYaw(np.radians(_vector3(rpy_deg,
                                                                  "fixed_pose.rpy_deg"))))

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


#: The volume types by their scenario key.
VOLUME_TYPES = {cls.kind: cls for cls in (TruncatedCone, PoseBall, FixedPose)}
