"""The via-volume protocol: the set of tool poses X_WG admitted at a via-point (paper §3.1).

Each volume has a nominal pose, a bounded parameter vector ``u`` (the search
coordinates, ``u = 0`` is the nominal pose), the map ``pose(u) -> X_WG``,
``contains(X_WG)``, ``add_constraints(ik, ...)``, which adds to a Drake
``InverseKinematics`` program the constraints every member satisfies, and
``glyphs(scale)``, its drawing for the report. The exact membership semantics are those
of DESIGN.md. A type is one module of this package whose class names its scenario
``kind`` and its ``Spec`` (the dataclass of its YAML entry, whose fields are the
constructor's arguments), registered in :data:`drakerelax.volumes.VOLUME_TYPES`.

The tool's approach axis is +z of G. Angles are between unit vectors.
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from drakerelax.volumes.meshes import cone_mesh

#: Membership tolerances (DESIGN.md): position in m, angles in rad.
TOL_M = 1e-5
TOL_RAD = 1e-4
#: The IK constraints of a volume are its bounds widened by this fraction of the
#: membership tolerance. Via-point IK also pins the target pose, which lies inside the
#: volume, often on its boundary: a bound that were exactly tight there would repeat the
#: pin as a second, redundant active constraint, and SNOPT fails on such degenerate
#: programs. The solution is still checked against the exact bounds.
IK_SLACK = 0.5


def project_disk(u, i, j, radius):
    """Scale the pair (u[i], u[j]) back onto the disk of the given radius (in place)."""
    norm = math.hypot(u[i], u[j])
    if norm > radius:
        scale = radius / norm if norm > 0 else 0.0
        u[i] *= scale
        u[j] *= scale


def roll_outside(roll, tolerance, tol_rad):
    """Words for a roll beyond ±tolerance (rad, with the membership slack), or ""."""
    if abs(roll) <= tolerance + tol_rad:
        return ""
    return f"roll {math.degrees(roll):.4f}° beyond ±{math.degrees(tolerance):.4f}°"


@dataclass(frozen=True)
class Glyph:
    """One piece of a volume's drawing, in world coordinates (m).

    ``kind`` is "mesh" (``points`` the vertices (N, 3), ``faces`` (M, 3) indices),
    "line" (``points`` a polyline (N, 3)) or "target" (``points`` one point (1, 3), a
    point of interest such as a cone's apex). ``role`` names its colour in the report.
    """

    kind: str
    name: str
    role: str
    points: np.ndarray
    faces: Optional[np.ndarray] = None


def axis_glyphs(p, axis, half_angle, length):
    """The cone of admitted approach axes at p as glyphs: the axis as a line and, when
    the cone is not degenerate (α > 0), its surface."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    p = np.asarray(p, float)
    glyphs = [Glyph("line", "axes/axis", "axis", np.array([p, p + length * axis]))]
    if half_angle > 0:
        vertices, faces = cone_mesh(p, axis, half_angle, length)
        glyphs.append(Glyph("mesh", "axes/cone", "axis_cone", vertices, faces))
    return glyphs


class ViaVolume:
    """Base class of the via-volume types.

    Attributes
    ----------
    lower, upper : ndarray
        Per-coordinate bounds of ``u``; a coordinate with ``lower == upper`` is fixed.
    parameter_names : list of str
    """

    kind = ""
    Spec = None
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

    def glyphs(self, scale):
        """The volume's drawing (a list of :class:`Glyph`); ``scale`` (m) is the size of
        symbolic glyphs such as approach-axis cones. By default: the nominal approach
        axis."""
        X = self.nominal_pose
        return axis_glyphs(X.translation(), X.rotation().matrix()[:, 2], 0.0, 0.5 * scale)

    def describe(self):
        return self.kind
