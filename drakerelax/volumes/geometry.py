"""Rotations, angles and bases shared by the volumes, the search and the report.

Rotations come from Drake: ``RotationMatrix`` of an ``AngleAxis`` for rotation vectors
(bit-for-bit what the volumes have always used, so the paper's table does not drift by
round-off) and ``RotationMatrix.MakeFromOneVector`` for a frame around one axis.
What is left here are the two angle formulas the libraries do not have in the form the
membership tests need (an angle between vectors that is accurate near 0 and π, and a
roll about a shared z axis).
"""

import math

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RotationMatrix


def cross3(a, b):
    """a × b of two 3-vectors: the same products and differences as ``np.cross`` (so the
    same bits), without its axis handling, which costs ~20 µs a call."""
    a0, a1, a2 = a.tolist() if isinstance(a, np.ndarray) else (float(v) for v in a)
    b0, b1, b2 = b.tolist() if isinstance(b, np.ndarray) else (float(v) for v in b)
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def angle_between(a, b):
    """Angle in [0, π] between two vectors; accurate near 0 and π (atan2 form)."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    if a.shape == b.shape == (3,):
        return math.atan2(np.linalg.norm(cross3(a, b)), float(np.dot(a, b)))
    return math.atan2(np.linalg.norm(np.cross(a, b)), float(np.dot(a, b)))


def rotation_about(w):
    """Rotation matrix exp([w]×) of the rotation vector ``w`` (axis · angle)."""
    w = np.asarray(w, float)
    angle = float(np.linalg.norm(w))
    if angle < 1e-15:
        return np.eye(3)
    return RotationMatrix(AngleAxis(angle, w / angle)).matrix()


def smallest_rotation(a, b):
    """Matrix of the smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    axis = np.cross(a, b)
    norm = np.linalg.norm(axis)
    angle = angle_between(a, b)
    if norm < 1e-12:
        if angle < 1.0:
            return np.eye(3)
        # Antiparallel: any half-turn about an axis ⟂ a will do.
        return rotation_about(math.pi * basis(a)[1])
    return rotation_about(angle * axis / norm)


def roll_about_z(R_reference, R):
    """Angle of the rotation R_referenceᵀ R about z, for two frames sharing their z axis."""
    R_rel = np.asarray(R_reference).T @ np.asarray(R)
    return math.atan2(R_rel[1, 0], R_rel[0, 0])


def wrap_angle(angle):
    """Angle wrapped to [-π, π)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def basis(direction):
    """``(d, e1, e2)``: the unit ``direction`` and two unit vectors completing it to a
    right-handed orthonormal basis (Drake's ``RotationMatrix.MakeFromOneVector``)."""
    R = RotationMatrix.MakeFromOneVector(np.asarray(direction, float), 2).matrix()
    return R[:, 2], R[:, 0], R[:, 1]
