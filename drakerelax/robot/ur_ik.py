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
from types import SimpleNamespace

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
    # Scalar float arithmetic on 3-tuples: one solve is a few hundred operations on
    # 3-vectors, where numpy's per-call cost dominated (4.6x slower, measured).
    def _constants(self):
        if not hasattr(self, "_t"):
            t = lambda v: tuple(float(x) for x in v)  # noqa: E731
            self._t = SimpleNamespace(
                w=[t(x) for x in self.w],
                o=[t(x) for x in self.o],
                P=t(self.P),
                W=t(self.W),
                w12=t(self._w12),
                u6=t(self._u6),
                arm=t(self._arm),
                gap=t(self._gap),
                R0=t(self.R0.reshape(-1)),
                p0=t(self.p0),
                beta=math.atan2(self._b5, self._a5),
            )
        return self._t

    def _branches(self, R_WG, p_WG, hint):
        """The solutions (q1..q6 in this arm's joint order) for the pose (R_WG as 9 floats,
        row-major; p_WG), up to eight, as tuples; ``hint`` gives φ at the singularity."""
        k, s3, s4 = self._constants(), self.s3, self.s4
        w, o = k.w, k.o
        R = _matmul_t(R_WG, k.R0)  # the joints' rotation R1 ... R6 = R_WG R0ᵀ
        t = _sub(p_WG, _matvec(R, k.p0))
        P = _add(_matvec(R, k.P), t)
        Po = _sub(P, o[0])
        Rw6, Ru6 = _matvec(R, w[5]), _matvec(R, k.u6)
        out = []
        for q1 in _cos_sin(_dot(Po, w[1]), _dot(Po, k.w12), self._c1):
            m6 = _turn(w[0], -q1, Rw6)  # M w6, with M = R1ᵀ R = Rot(w2, φ) R5 R6
            mu = _turn(w[0], -q1, Ru6)
            # ω2 lies in the plane ⟂ ω5, so ω2ᵀ M ω6 = cos(q5 - β), and its sine is
            # |ω2 × M ω6|: atan2 keeps q5 exact near q5 = β.
            spread = math.atan2(_norm(_cross3(w[1], m6)), _dot(w[1], m6))
            for q5 in (k.beta + spread, k.beta - spread):
                v = _turn(w[4], q5, w[5])
                if _norm(_cross3(v, w[1])) < WRIST_SINGULAR_TOL:
                    phi = hint[1] + s3 * hint[2] + s4 * hint[3]
                else:
                    phi = _angle3(w[1], v, m6)
                Nu = _turn(w[4], -q5, _turn(w[1], -phi, mu))  # R6 u6
                q6 = _angle3(w[5], k.u6, Nu)
                # W (on axes 4 and 5): E2 E3 W = E1⁻¹ (g g0⁻¹) E6⁻¹ W.
                x = _add(o[5], _turn(w[5], -q6, _sub(k.W, o[5])))
                x = _sub(_add(_matvec(R, x), t), o[0])
                target = _add(o[0], _turn(w[0], -q1, x))
                for q2, q3 in self._planar(target):
                    out.append((q1, q2, q3, s4 * (phi - q2 - s3 * q3), q5, q6))
        return out

    def _planar(self, target):
        """(q2, q3) pairs with Rot2(q2) Rot3(q3) W = target (about axes 2 and 3)."""
        k = self._t
        n, w3 = k.w[1], k.w[2]
        reach = _sub(target, k.o[1])
        reach = _sub(reach, _scale(n, _dot(reach, n)))
        # |gap + Rot3(q3) arm|² = |reach|², in the plane ⟂ axis 2 (arm, gap: constants).
        c = 0.5 * (_dot(reach, reach) - self._norms3)
        pairs = []
        for q3 in _cos_sin(self._a3, self._b3, c):
            moved = _add(k.gap, _turn(w3, q3, k.arm))
            pairs.append((_angle3(n, moved, reach), q3))
        return pairs

    def solve_all(self, X_WG, q_hint=None):
        """All eight branches for the tool pose ``X_WG``: ndarray (8, 6) in plant order,
        angles wrapped to (-π, π], NaN rows where unreachable (shoulder × wrist × elbow).
        ``q_hint`` (plant order) gives φ at a wrist singularity."""
        hint = [0.0] * 6 if q_hint is None else np.asarray(q_hint, float)[self.index].tolist()
        R = tuple(X_WG.rotation().matrix().reshape(-1).tolist())
        found = self._branches(R, tuple(X_WG.translation().tolist()), hint)
        out = np.full((8, 6), np.nan)
        if found:
            out[: len(found)] = found
        out = np.pi - np.mod(np.pi - out, _TWO_PI)
        Q = np.full_like(out, np.nan)
        Q[:, self.index] = out
        return Q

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
        whole turns towards it; the smallest ``sum((weights * (q - q_warm))**2)``), in
        plant order, or None."""
        q_warm = np.asarray(q_warm, float)
        ref = q_warm[self.index].tolist()
        R = tuple(X_WG.rotation().matrix().reshape(-1).tolist())
        found = self._branches(R, tuple(X_WG.translation().tolist()), ref)
        lower, upper, weights = self._limits()
        best, best_cost = None, math.inf
        for q in found:
            fitted = []
            for j in range(6):
                v = q[j]
                turns = round((ref[j] - v) / _TWO_PI)
                if turns:
                    v += turns * _TWO_PI
                if v > upper[j] + 1e-12:
                    v -= _TWO_PI
                elif v < lower[j] - 1e-12:
                    v += _TWO_PI
                if not lower[j] - 1e-12 <= v <= upper[j] + 1e-12:
                    break
                fitted.append(v)
            else:
                cost = sum(((fitted[j] - ref[j]) * weights[j]) ** 2 for j in range(6))
                if cost < best_cost:
                    best, best_cost = fitted, cost
        if best is None:
            return None
        out = q_warm.copy()
        out[self.index] = np.clip(best, self.lower, self.upper)
        return out

    def _limits(self):
        if not hasattr(self, "_limit_lists"):
            self._limit_lists = (
                self.lower.tolist(),
                self.upper.tolist(),
                self.weights.tolist(),
            )
        return self._limit_lists


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross3(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def _norm(a):
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def _matvec(M, v):
    """M (9 floats, row-major) times v."""
    return (
        M[0] * v[0] + M[1] * v[1] + M[2] * v[2],
        M[3] * v[0] + M[4] * v[1] + M[5] * v[2],
        M[6] * v[0] + M[7] * v[1] + M[8] * v[2],
    )


def _matmul_t(A, B):
    """A Bᵀ for 3x3 matrices as 9 floats, row-major."""
    return tuple(
        A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2]
        for i in range(3)
        for j in range(3)
    )


def _turn(axis, angle, v):
    """v rotated about the unit ``axis`` by ``angle`` (Rodrigues)."""
    c, s = math.cos(angle), math.sin(angle)
    k = _cross3(axis, v)
    d = _dot(axis, v) * (1.0 - c)
    return (
        v[0] * c + k[0] * s + axis[0] * d,
        v[1] * c + k[1] * s + axis[1] * d,
        v[2] * c + k[2] * s + axis[2] * d,
    )


def _angle3(axis, u, v):
    """The rotation about ``axis`` taking u to v (their parts ⟂ axis)."""
    u = _sub(u, _scale(axis, _dot(u, axis)))
    v = _sub(v, _scale(axis, _dot(v, axis)))
    return math.atan2(_dot(axis, _cross3(u, v)), _dot(u, v))
