"""Closed-form inverse kinematics of UR-type 6R arms (offset wrist), in the product of
exponentials read from the Drake plant at q = 0.

Which robots qualify
--------------------
Six revolute joints in series from the world to the tool frame (welds anywhere between),
the plant having no other degrees of freedom, and, at q = 0: axis 1 ⊥ axis 2; axes 2, 3
and 4 parallel; axis 5 ⊥ axis 4 and meeting it; axis 6 ⊥ axis 5 and meeting it. Universal
Robots' UR3/5/10/16/20/30 (CB3 and e-Series) and their clones are of this class; the
ortho-parallel arms with a spherical wrist are not (:mod:`analytic_ik` solves those).

The solution (up to eight branches: shoulder × wrist × elbow), with P the meeting point
of axes 5 and 6 and W that of axes 4 and 5, both fixed points of the joints after them:

1. q1: joints 2-4 turn about parallel axes, so they keep P's component along axis 2;
   P's target position is known, so q1 solves a cos q1 + b sin q1 = c.
2. q5, q6 and φ = q2 ± q3 ± q4: the orientation left after q1 is Rot(ω2, φ) Rot(ω5, q5)
   Rot(ω6, q6), a generalised Euler decomposition.
3. q3, q2: W's target is reached by the planar two-link arm of joints 2 and 3 (the
   distance to axis 2 gives q3, then the rotation about axis 2 gives q2); q4 = the rest
   of φ.

Singularities: with axis 6 parallel to axis 2 (q5 = 0 mod π on a UR) only φ + q6 is
determined, so φ follows the hint (the warm start) and q6 is solved exactly for it.
"""

import math

import numpy as np

from drakerelax.errors import ModelError

#: Geometric tolerance of the class test (unit-vector components, metres).
GEOMETRY_TOL = 1e-9
#: |v × ω2| below which the wrist counts as singular and φ is taken from the hint.
WRIST_SINGULAR_TOL = 1e-9
_TWO_PI = 2.0 * math.pi


def _cross(a, b):
    """a × b of two 3-vectors (np.cross costs ten times more on one pair)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def _rot(axis, angle):
    """Rotation matrix about the unit ``axis`` by ``angle`` (Rodrigues)."""
    x, y, z = axis
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def _angle_between(axis, u, v):
    """The rotation about ``axis`` taking u to v (their parts ⟂ axis)."""
    u = u - np.dot(u, axis) * axis
    v = v - np.dot(v, axis) * axis
    return math.atan2(float(np.dot(axis, _cross(u, v))), float(np.dot(u, v)))


def _cos_sin(a, b, c):
    """Both θ with a cos θ + b sin θ = c, or () when none (a target up to 1e-12 beyond
    the reach is put on the boundary)."""
    rho = math.hypot(a, b)
    if rho < 1e-15 or abs(c) > rho * (1.0 + 1e-12):
        return ()
    base, spread = math.atan2(b, a), math.acos(max(-1.0, min(1.0, c / rho)))
    return (base + spread, base - spread)


def _meeting_point(p, u, q, v, tol):
    """The point where lines p + s u and q + t v meet, or None."""
    w, b = p - q, float(np.dot(u, v))
    den = 1.0 - b * b
    if den < 1e-12:
        return None
    d, e = float(np.dot(u, w)), float(np.dot(v, w))
    s, t = (b * e - d) / den, (e - b * d) / den
    x, y = p + s * u, q + t * v
    return x if np.linalg.norm(x - y) <= tol else None


class OffsetWristIK:
    """All closed-form IK branches of a UR-type arm, in the plant's own joint coordinates.

    Build with :meth:`from_robot`. Same interface as
    :class:`~drakerelax.robot.analytic_ik.OrthoParallelIK`: :meth:`solve_all`,
    :meth:`solve_all_batch`, :meth:`nearest`; ``index``, ``lower``, ``upper``, ``weights``.
    """

    def __init__(self, robot, joints, tol=GEOMETRY_TOL):
        plant = robot.plant
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, np.zeros(plant.num_positions()))
        w, o = [], []
        for joint in joints:
            X_WF = joint.frame_on_parent().CalcPoseInWorld(context)
            axis = X_WF.rotation().multiply(np.asarray(joint.revolute_axis(), float))
            w.append(axis / np.linalg.norm(axis))
            o.append(X_WF.translation())
        self._check_class(w, o, tol)
        self.w, self.o = w, o
        self.W = _meeting_point(o[3], w[3], o[4], w[4], 1e-6)
        self.P = _meeting_point(o[4], w[4], o[5], w[5], 1e-6)
        self.s3, self.s4 = float(np.dot(w[2], w[1])), float(np.dot(w[3], w[1]))
        # Per-arm constants of the equations in solve_all and _planar.
        self._w12 = _cross(w[0], w[1])
        self._c1 = float(np.dot(self.P - o[0], w[1]))
        self._a5, self._b5 = float(np.dot(w[1], w[5])), float(np.dot(w[1], _cross(w[4], w[5])))
        u = _cross(w[5], [1.0, 0.0, 0.0])
        self._u6 = u if np.linalg.norm(u) >= 0.5 else _cross(w[5], [0.0, 1.0, 0.0])
        n = w[1]
        arm = self.W - o[2]
        self._arm = arm - np.dot(arm, n) * n
        gap = o[2] - o[1]
        self._gap = gap - np.dot(gap, n) * n
        self._a3 = float(np.dot(self._arm, self._gap))
        self._b3 = float(np.dot(_cross(w[2], self._arm), self._gap))
        self._norms3 = float(np.dot(self._arm, self._arm) + np.dot(self._gap, self._gap))
        X_WG0 = robot.tool_frame.CalcPoseInWorld(context)
        self.R0, self.p0 = X_WG0.rotation().matrix(), X_WG0.translation()
        self.index = np.array([j.position_start() for j in joints])
        self.lower = robot.position_lower[self.index]
        self.upper = robot.position_upper[self.index]
        v = robot.velocity_limits[self.index]
        self.weights = np.where(np.isfinite(v) & (v > 0), 1.0 / v, 1.0)

    @classmethod
    def from_robot(cls, robot, joints, tol=GEOMETRY_TOL):
        """The solver for ``robot`` (``joints``: its six revolute joints, base first)."""
        return cls(robot, joints, tol)

    @staticmethod
    def _check_class(w, o, tol):
        def fail(why):
            raise ModelError(f"analytic IK: not a UR-type (offset-wrist) arm either: {why}")

        if abs(np.dot(w[0], w[1])) > tol:
            fail("axes 1 and 2 are not perpendicular")
        for k in (2, 3):
            if np.linalg.norm(np.cross(w[1], w[k])) > tol:
                fail(f"axes 2 and {k + 1} are not parallel")
        if abs(np.dot(w[3], w[4])) > tol or abs(np.dot(w[4], w[5])) > tol:
            fail("axes 4-5 or 5-6 are not perpendicular")
        if _meeting_point(o[3], w[3], o[4], w[4], 1e-6) is None:
            fail("axes 4 and 5 do not meet")
        if _meeting_point(o[4], w[4], o[5], w[5], 1e-6) is None:
            fail("axes 5 and 6 do not meet")
        if np.linalg.norm(np.cross(w[1], o[2] - o[1])) < tol:
            fail("axes 2 and 3 coincide")

    # -- solving ----------------------------------------------------------------------
    def solve_all(self, X_WG, q_hint=None):
        """All eight branches for the tool pose ``X_WG``: ndarray (8, 6) in plant order,
        angles wrapped to (-π, π], NaN rows where unreachable. ``q_hint`` (plant order)
        gives φ at a wrist singularity."""
        w, o, s3, s4 = self.w, self.o, self.s3, self.s4
        hint = np.zeros(6) if q_hint is None else np.asarray(q_hint, float)[self.index]
        R = X_WG.rotation().matrix() @ self.R0.T  # the joints' rotation R1 ... R6
        t = X_WG.translation() - R @ self.p0  # and translation: g g0⁻¹ = (R, t)
        P = R @ self.P + t  # where axes 5-6 meet, in the target
        out = np.full((8, 6), np.nan)
        row = 0
        a, b = float(np.dot(P - o[0], w[1])), float(np.dot(P - o[0], self._w12))
        for q1 in _cos_sin(a, b, self._c1) or (math.nan, math.nan):
            if math.isnan(q1):
                row += 4
                continue
            R1 = _rot(w[0], q1)
            M = R1.T @ R  # = Rot(w2, φ) Rot(w5, q5) Rot(w6, q6)
            # q5: w2ᵀ M w6 = w2ᵀ Rot(w5, q5) w6, as Rot(w2)ᵀ w2 = w2 and Rot(w6) w6 = w6.
            # ω2 lies in the plane ⟂ ω5, so (a5, b5) = (cos β, sin β) and ω2ᵀ M ω6 =
            # cos(q5 - β); its sine is |ω2 × M ω6|: atan2 keeps q5 exact near q5 = β.
            m6 = M @ w[5]
            spread = math.atan2(float(np.linalg.norm(_cross(w[1], m6))), float(w[1] @ m6))
            beta = math.atan2(self._b5, self._a5)
            for q5 in (beta + spread, beta - spread):
                R5 = _rot(w[4], q5)
                v = R5 @ w[5]
                if np.linalg.norm(_cross(v, w[1])) < WRIST_SINGULAR_TOL:
                    phi = hint[1] + s3 * hint[2] + s4 * hint[3]
                else:
                    phi = _angle_between(w[1], v, M @ w[5])
                N = (_rot(w[1], phi) @ R5).T @ M  # = Rot(w6, q6)
                q6 = _angle_between(w[5], self._u6, N @ self._u6)
                pairs = self._planar(self._wrist_point(R, t, R1, o[0], q6))
                for q2, q3 in pairs:
                    q4 = s4 * (phi - q2 - s3 * q3)
                    out[row] = (q1, q2, q3, q4, q5, q6)
                    row += 1
                row += 2 - len(pairs)
        out = np.pi - np.mod(np.pi - out, _TWO_PI)
        Q = np.full_like(out, np.nan)
        Q[:, self.index] = out
        return Q

    def _wrist_point(self, R, t, R1, p1, q6):
        """Where joints 2 and 3 alone must take W: E2 E3 W = E1⁻¹ (g g0⁻¹) E6⁻¹ E5⁻¹ W,
        and E4 W = E5⁻¹ W = W (W is on axes 4 and 5)."""
        w, o = self.w, self.o
        x = o[5] + _rot(w[5], -q6) @ (self.W - o[5])
        x = R @ x + t
        return p1 + R1.T @ (x - p1)

    def _planar(self, target):
        """(q2, q3) pairs with Rot2(q2) Rot3(q3) W = target (about axes 2 and 3)."""
        n, w3 = self.w[1], self.w[2]
        reach = target - self.o[1]
        reach = reach - np.dot(reach, n) * n
        # |gap + Rot3(q3) arm|² = |reach|², in the plane ⟂ axis 2 (arm, gap: constants).
        c = 0.5 * (float(np.dot(reach, reach)) - self._norms3)
        a, b, arm, gap = self._a3, self._b3, self._arm, self._gap
        pairs = []
        for q3 in _cos_sin(a, b, c):
            moved = gap + _rot(w3, q3) @ arm
            pairs.append((_angle_between(n, moved, reach), q3))
        return pairs

    def solve_all_batch(self, R, p, q_hint=None):
        """:meth:`solve_all` for N poses ``R`` (N, 3, 3), ``p`` (N, 3): shape (N, 8, 6)."""
        from pydrake.math import RigidTransform, RotationMatrix

        R, p = np.asarray(R, float).reshape(-1, 3, 3), np.asarray(p, float).reshape(-1, 3)
        hints = np.broadcast_to(
            np.zeros(len(self.index)) if q_hint is None else np.asarray(q_hint, float),
            (len(R), max(self.index) + 1 if q_hint is None else np.shape(q_hint)[-1]),
        )
        return np.array(
            [
                self.solve_all(
                    RigidTransform(RotationMatrix(r), x), h if q_hint is not None else None
                )
                for r, x, h in zip(R, p, hints)
            ]
        )

    def nearest(self, X_WG, q_warm):
        """The branch within the joint limits nearest ``q_warm`` (each joint shifted by
        whole turns towards it; the smallest ``sum((weights * (q - q_warm))**2)``), or
        None."""
        q_warm = np.asarray(q_warm, float)
        ref = q_warm[self.index]
        Q = self.solve_all(X_WG, q_warm)[:, self.index]
        Q = Q[~np.isnan(Q).any(axis=1)]
        if not len(Q):
            return None
        Q = Q + np.round((ref - Q) / _TWO_PI) * _TWO_PI
        Q = np.where(Q > self.upper + 1e-12, Q - _TWO_PI, Q)
        Q = np.where(Q < self.lower - 1e-12, Q + _TWO_PI, Q)
        inside = np.all((Q >= self.lower - 1e-12) & (Q <= self.upper + 1e-12), axis=1)
        if not inside.any():
            return None
        Q = Q[inside]
        best = Q[int(np.argmin((((Q - ref) * self.weights) ** 2).sum(axis=1)))]
        out = q_warm.copy()
        out[self.index] = np.clip(best, self.lower, self.upper)
        return out
