"""Closed-form inverse kinematics of ortho-parallel 6R arms with a spherical wrist (OPW).

After Brandstötter, Angerer and Hofbaur (2014): seven lengths a1, a2, b, c1, c2, c3, c4
and a sign and offset per joint describe the arm; the inverse has up to eight branches
(shoulder x elbow x wrist flip). Every parameter is read from the Drake plant at q = 0.

Which robots qualify
--------------------
Exactly six revolute joints in series from the world to the tool frame (welds anywhere
between), the plant having no other degrees of freedom, and

* axis 1 perpendicular to axis 2, axis 2 parallel to axis 3 (the ortho-parallel basis:
  the wrist centre then moves in a plane that contains axis 1 up to the offset b);
* axis 3 perpendicular to axis 4 (the forearm roll lies in that plane);
* axes 4, 5 and 6 meeting in one point, with 4 ⊥ 5 and 5 ⊥ 6 (orthogonal spherical
  wrist: position and orientation decouple, and the wrist is a Z-Y-Z Euler triple).

KUKA KR, ABB IRB (non-offset-wrist models), Fanuc M/R, Stäubli TX/RX, Yaskawa GP and the
bundled ``carm_robot`` qualify. Universal Robots (UR3/5/10, offset wrist), Kinova and
other 7R or non-spherical-wrist arms do not; :meth:`OrthoParallelIK.from_robot` says why.
"""

import math

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from drakerelax.errors import ModelError
from drakerelax.robot.chain import joint_path

#: Geometric tolerance of the class test (unit-vector components, metres).
GEOMETRY_TOL = 1e-9
#: |sin q5| below which the wrist counts as singular and q4 is taken from the hint (rad).
WRIST_SINGULAR_TOL = 1e-9
#: Distance of the wrist centre from axis 1 below which q1 is taken from the hint (m).
SHOULDER_SINGULAR_TOL = 1e-9
_TWO_PI = 2.0 * math.pi


def _chain_joints(robot):
    """The revolute joints from the world to the tool body, base first (welds on the way,
    either way round, are fixed transforms)."""
    path = joint_path(robot.plant, robot.tool_frame.body())
    if path is None:
        raise ModelError(
            f"analytic IK: body '{robot.tool_frame.body().name()}' is not connected to the "
            "world (not a serial chain)"
        )
    joints = []
    for joint, forward in path:
        if joint.type_name() not in ("revolute", "weld"):
            raise ModelError(
                f"analytic IK: joint '{joint.name()}' is {joint.type_name()}; "
                "only revolute and fixed joints qualify"
            )
        if joint.type_name() == "revolute":
            if not forward:
                raise ModelError(
                    f"analytic IK: joint '{joint.name()}' turns its parent link about the "
                    "world (the model's tree is rooted beyond it)"
                )
            joints.append(joint)
    return joints


def _closest_points(p, u, q, v):
    """Closest points of the lines p + s u and q + t v (u, v unit, not parallel)."""
    w, b = p - q, float(np.dot(u, v))
    d, e = float(np.dot(u, w)), float(np.dot(v, w))
    den = 1.0 - b * b
    s, t = (b * e - d) / den, (e - b * d) / den
    return p + s * u, q + t * v


def _rot(axis, t):
    return getattr(RotationMatrix, f"Make{axis}Rotation")(t).matrix()


class OrthoParallelIK:
    """All closed-form IK branches of an OPW arm, in the plant's own joint coordinates.

    Build with :meth:`from_robot`. Joint angles map to the paper's as
    ``theta = sign * q + offset``; ``X_WO`` is the OPW base frame (z on axis 1, origin on
    axis 1 nearest the model's base origin) and ``X_EG`` the tool frame G in the OPW
    flange frame E (z on axis 6, origin c4 beyond the wrist centre). The wrist centre is
    a fixed point of G, so any tool frame fixed to link 6 works without a flange model.

    Singularities: at q5 = 0 (mod pi) only q4 +- q6 is determined, so q4 follows the hint
    (the warm start in :meth:`nearest`) and q6 is solved exactly for it; with the wrist
    centre on axis 1 (b = 0) q1 follows the hint; a target up to 1e-12 beyond the reach
    (in the elbow cosine) is put on the boundary.

    Attributes: ``a1, a2, b, c1, c2, c3, c4`` (m; a1, c3 >= 0), ``sign, offset`` (6,),
    ``X_WO, X_EG``, ``index`` (position index in q of OPW joint k), and ``lower, upper,
    weights`` (6,): joint limits and the metric of :meth:`nearest` (1 / velocity limit).
    """

    def __init__(self, robot, joints, tol):
        plant = robot.plant
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, np.zeros(plant.num_positions()))
        w, o = [], []  # world axes and axis points at q = 0
        for joint in joints:
            X_WF = joint.frame_on_parent().CalcPoseInWorld(context)
            w.append(X_WF.rotation().multiply(np.asarray(joint.revolute_axis(), float)))
            o.append(X_WF.translation())
        w = [x / np.linalg.norm(x) for x in w]
        _check_class(w, o, tol)
        C = _closest_points(o[3], w[3], o[4], w[4])[0]  # wrist centre
        X_WG0 = robot.tool_frame.CalcPoseInWorld(context)

        # OPW base frame O: z = axis 1, y = +-axis 2 chosen so that a1 >= 0.
        z = w[0]
        origin = o[0] + z * float(np.dot(robot.X_WB.translation() - o[0], z))
        y = w[1] if np.dot(np.cross(w[1], z), o[1] - origin) >= 0 else -w[1]
        R_WO = np.column_stack([np.cross(y, z), y, z])
        P2, P3, CO = (R_WO.T @ (x - origin) for x in (o[1], o[2], C))
        self.a1, self.c1, self.b = P2[0], P2[2], CO[1]
        v2, v3 = P3 - P2, CO - P3
        self.c2 = math.hypot(v2[0], v2[2])  # in-plane: P2, P3 may differ along axis 2
        offset2 = math.atan2(v2[0], v2[2])
        s4 = 1.0 if np.dot(v3, R_WO.T @ w[3]) >= 0 else -1.0  # so that c3 >= 0
        d4 = s4 * (R_WO.T @ w[3])
        theta_f = math.atan2(d4[0], d4[2])  # forearm direction, from z towards x
        self.c3 = float(np.dot(v3, d4))
        self.a2 = float(np.dot(v3, [math.cos(theta_f), 0.0, -math.sin(theta_f)]))
        R_Oc = _rot("Y", theta_f)  # forearm frame at q = 0
        w5 = R_Oc.T @ R_WO.T @ w[4]
        offset4 = math.atan2(-w5[0], w5[1])
        w6 = (R_WO @ R_Oc @ _rot("Z", offset4)).T @ w[5]
        offset5 = math.atan2(w6[0], w6[2])
        self.sign = np.array(
            [1.0, float(np.dot(y, w[1])), float(np.dot(y, w[2])), s4, 1.0, 1.0]
        ).round()
        self.offset = np.array([0.0, offset2, theta_f - offset2, offset4, offset5, 0.0])
        R_Oe = R_Oc @ _rot("Z", offset4) @ _rot("Y", offset5)
        self.c4 = float(np.dot(o[5] - C, w[5]))  # flange = joint 6 frame, along axis 6
        self.X_WO = RigidTransform(RotationMatrix(R_WO), origin)
        X_WE = RigidTransform(RotationMatrix(R_WO @ R_Oe), C + self.c4 * w[5])
        self.X_EG = X_WE.inverse().multiply(X_WG0)

        self.index = np.array([j.position_start() for j in joints])
        self.lower = robot.position_lower[self.index]
        self.upper = robot.position_upper[self.index]
        v = robot.velocity_limits[self.index]
        self.weights = np.where(np.isfinite(v) & (v > 0), 1.0 / v, 1.0)
        # Per-target constants: wrist centre in G, and the OPW frame products.
        self._c_G = X_WG0.inverse().multiply(C)
        self._R_OW = R_WO.T
        self._p_WO = origin
        self._R_GE = self.X_EG.rotation().matrix().T
        self._k = math.hypot(self.a2, self.c3)
        self._psi3 = math.atan2(self.a2, self.c3)
        self._c_O = self._R_OW @ origin
        self._lists = [x.tolist() for x in (self.sign, self.offset, self.lower, self.upper)]
        self._lists.append(self.weights.tolist())

    @classmethod
    def from_robot(cls, robot, tol=GEOMETRY_TOL):
        """The solver for ``robot``'s plant; ModelError (one line, why) outside the class."""
        nq = robot.plant.num_positions()
        if nq != 6:
            raise ModelError(f"analytic IK: the plant has {nq} positions; a 6R arm has 6")
        joints = _chain_joints(robot)
        if len(joints) != 6:
            raise ModelError(
                f"analytic IK: {len(joints)} revolute joints between the world "
                "and the tool; an OPW arm has 6"
            )
        return cls(robot, joints, tol)

    @classmethod
    def closed_form(cls, robot, tol=GEOMETRY_TOL):
        """The closed form of ``robot``: ortho-parallel with a spherical wrist (this
        class), else UR-type with an offset wrist (:class:`~drakerelax.robot.ur_ik.
        OffsetWristIK`); ModelError naming why neither applies."""
        try:
            return cls.from_robot(robot, tol)
        except ModelError as error:
            if "ortho-parallel arm" not in str(error):
                raise  # not six revolute joints in series: no closed form of either kind
            ortho = str(error)
        from drakerelax.robot.ur_ik import OffsetWristIK

        try:
            return OffsetWristIK.from_robot(robot, _chain_joints(robot))
        except ModelError as error:
            why = str(error).removeprefix("analytic IK: ")
            raise ModelError(f"{ortho}; {why}") from None

    # -- solving ----------------------------------------------------------------------
    def solve_all_batch(self, R, p, q_hint=None):
        """All eight branches for N tool poses ``R`` (N, 3, 3) = R_WG and ``p`` (N, 3) = p_WG.

        ``q_hint`` (N, 6) or (6,), zero by default, gives the joints that are free at a
        singularity. Returns Q, shape (N, 8, 6): plant-order joint angles wrapped to
        (-pi, pi], whole NaN rows where out of reach; branch = 4 shoulder + 2 elbow + wrist.
        """
        R = np.asarray(R, float).reshape(-1, 3, 3)
        p = np.asarray(p, float).reshape(-1, 3)
        n = R.shape[0]
        hint = (
            np.zeros((n, 6))
            if q_hint is None
            else np.broadcast_to(np.asarray(q_hint, float)[..., self.index], (n, 6))
        )
        hint = self.sign * hint + self.offset  # in OPW angles
        R_OE = self._R_OW @ R @ self._R_GE
        c = (p + R @ self._c_G - self._p_WO) @ self._R_OW.T  # wrist centre in O
        X, Y, Z = c[:, 0:1], c[:, 1:2], c[:, 2:3]

        # Shoulder: the wrist centre is at (u, b) in the arm plane rotated by q1.
        with np.errstate(invalid="ignore"):
            u = np.sqrt(X * X + Y * Y - self.b**2) * np.array([1.0, -1.0])  # (n, 2)
        q1 = np.arctan2(Y, X) - np.arctan2(self.b, u)
        on_axis = np.hypot(X, Y) < SHOULDER_SINGULAR_TOL
        q1 = np.where(on_axis, hint[:, 0:1] + np.array([0.0, math.pi]), q1)

        # Elbow: two-link planar arm, lengths c2 and k = |(a2, c3)|, in (x, z).
        dx, dz = u - self.a1, Z - self.c1
        k, c2 = self._k, self.c2
        cos3 = (dx * dx + dz * dz - c2 * c2 - k * k) / (2.0 * c2 * k)
        cos3 = np.where(np.abs(cos3) <= 1.0 + 1e-12, np.clip(cos3, -1.0, 1.0), np.nan)
        phi = np.arccos(cos3)[:, :, None] * np.array([1.0, -1.0])  # (n, 2, 2)
        q2 = np.arctan2(dx, dz)[:, :, None] - np.arctan2(k * np.sin(phi), c2 + k * np.cos(phi))
        q3 = phi - self._psi3
        q1 = np.broadcast_to(q1[:, :, None], q2.shape).reshape(n, 4)
        q2, q3 = q2.reshape(n, 4), q3.reshape(n, 4)

        # Wrist: R_cE = (Rz(q1) Ry(q2 + q3))^T R_OE = Rz(q4) Ry(q5) Rz(q6).
        c1, s1 = np.cos(q1)[..., None], np.sin(q1)[..., None]
        c23, s23 = np.cos(q2 + q3)[..., None], np.sin(q2 + q3)[..., None]
        m0, m1, m2 = R_OE[:, None, 0], R_OE[:, None, 1], R_OE[:, None, 2]
        r0 = c1 * m0 + s1 * m1
        r1 = c1 * m1 - s1 * m0
        n0, n2 = c23 * r0 - s23 * m2, s23 * r0 + c23 * m2  # rows 0, 2 of R_cE; row 1 = r1
        q4 = np.arctan2(r1[..., 2], n0[..., 2])
        singular = np.hypot(r1[..., 2], n0[..., 2]) < WRIST_SINGULAR_TOL
        q4 = np.where(singular, hint[:, 3:4], q4)[..., None] + np.array([0.0, math.pi])
        c4, s4 = np.cos(q4)[..., None], np.sin(q4)[..., None]
        # Ry(q5) Rz(q6) = Rz(-q4) R_cE: exact for the q4 chosen, also at the singularity.
        n0, r1 = n0[:, :, None], r1[:, :, None]
        p0, p1 = c4 * n0 + s4 * r1, c4 * r1 - s4 * n0
        q5 = np.arctan2(p0[..., 2], n2[:, :, None, 2])
        q6 = np.arctan2(p1[..., 0], p1[..., 1])

        arm = [np.repeat(x, 2, axis=1) for x in (q1, q2, q3)]
        theta = np.stack(arm + [x.reshape(n, 8) for x in (q4, q5, q6)], axis=-1)
        q_opw = (theta - self.offset) * self.sign
        q_opw = np.pi - np.mod(np.pi - q_opw, 2.0 * np.pi)  # wrap to (-pi, pi]
        q_opw[np.isnan(q_opw).any(axis=-1)] = np.nan  # whole rows, not just q2...q6
        Q = np.empty_like(q_opw)
        Q[..., self.index] = q_opw
        return Q

    def solve_all(self, X_WG, q_hint=None):
        """All eight branches for the tool pose ``X_WG``: ndarray (8, 6), NaN rows where
        unreachable. See :meth:`solve_all_batch`."""
        return self.solve_all_batch(
            X_WG.rotation().matrix()[None], X_WG.translation()[None], q_hint
        )[0]

    def nearest(self, X_WG, q_warm):
        """The branch within the joint limits nearest ``q_warm``, or None.

        Each joint is shifted by a multiple of 2 pi to the value nearest ``q_warm`` that
        lies within its limits; branches with a joint outside its limits are dropped; of
        the rest, the one with the smallest ``sum((weights * (q - q_warm))**2)`` (a
        time-scaled distance) is returned, in plant order. Free joints at singularities
        follow ``q_warm``.
        """
        # Scalar math: ~5x faster than solve_all_batch with N = 1 (same formulas, tested).
        q_warm = np.asarray(q_warm, float)
        hint = (q_warm[self.index] * self.sign + self.offset).tolist()
        M = self._R_OW @ X_WG.rotation().matrix()
        (e00, e01, e02), (e10, e11, e12), (e20, e21, e22) = (M @ self._R_GE).tolist()
        X, Y, Z = (M @ self._c_G + self._R_OW @ X_WG.translation() - self._c_O).tolist()
        a1, b, c1, c2, k = self.a1, self.b, self.c1, self.c2, self._k
        ref = q_warm[self.index].tolist()
        sign, offset, lower, upper, weights = self._lists

        def fit(j, theta):
            """Joint j's model value nearest ref within the limits, or None."""
            v = (theta - offset[j]) * sign[j]
            # Whole turns towards ref, added only when there are any: the solution's bits
            # then do not depend on the warm start (a re-evaluation elsewhere, chained
            # from another warm start, gives the same path to the last bit).
            turns = round((ref[j] - v) / _TWO_PI)
            if turns:
                v += turns * _TWO_PI
            if v > upper[j] + 1e-12:
                v -= _TWO_PI  # the next turn may still be inside
            elif v < lower[j] - 1e-12:
                v += _TWO_PI
            return v if lower[j] - 1e-12 <= v <= upper[j] + 1e-12 else None

        # Joints are fitted as soon as they are known, so a branch whose shoulder or
        # elbow is outside its limits costs no wrist work.
        best, best_cost = None, math.inf
        rho2 = X * X + Y * Y - b * b
        if rho2 < 0.0:
            return None
        rho, on_axis = math.sqrt(rho2), math.hypot(X, Y) < SHOULDER_SINGULAR_TOL
        for u, turn in ((rho, 0.0), (-rho, math.pi)):
            q1 = hint[0] + turn if on_axis else math.atan2(Y, X) - math.atan2(b, u)
            v1 = fit(0, q1)
            dx, dz = u - a1, Z - c1
            cos3 = (dx * dx + dz * dz - c2 * c2 - k * k) / (2.0 * c2 * k)
            if v1 is None or abs(cos3) > 1.0 + 1e-12:
                continue
            cs1, sn1 = math.cos(q1), math.sin(q1)
            r0 = (cs1 * e00 + sn1 * e10, cs1 * e01 + sn1 * e11, cs1 * e02 + sn1 * e12)
            r1 = (cs1 * e10 - sn1 * e00, cs1 * e11 - sn1 * e01, cs1 * e12 - sn1 * e02)
            acos3 = math.acos(max(-1.0, min(1.0, cos3)))
            for phi in (acos3, -acos3):
                q2 = math.atan2(dx, dz) - math.atan2(k * math.sin(phi), c2 + k * math.cos(phi))
                q3 = phi - self._psi3
                v2, v3 = fit(1, q2), fit(2, q3)
                if v2 is None or v3 is None:
                    continue
                cs23, sn23 = math.cos(q2 + q3), math.sin(q2 + q3)
                n0 = (
                    cs23 * r0[0] - sn23 * e20,
                    cs23 * r0[1] - sn23 * e21,
                    cs23 * r0[2] - sn23 * e22,
                )
                n22 = sn23 * r0[2] + cs23 * e22
                if math.hypot(r1[2], n0[2]) < WRIST_SINGULAR_TOL:
                    q4 = hint[3]
                else:
                    q4 = math.atan2(r1[2], n0[2])
                cs4, sn4 = math.cos(q4), math.sin(q4)
                p02 = cs4 * n0[2] + sn4 * r1[2]
                p10, p11 = cs4 * r1[0] - sn4 * n0[0], cs4 * r1[1] - sn4 * n0[1]
                # The wrist flip q4 + pi negates rows 0 and 1 of Rz(-q4) R_cE.
                for w4, w5, w6 in (
                    (q4, math.atan2(p02, n22), math.atan2(p10, p11)),
                    (q4 + math.pi, math.atan2(-p02, n22), math.atan2(-p10, -p11)),
                ):
                    q = (v1, v2, v3, fit(3, w4), fit(4, w5), fit(5, w6))
                    if None in q:
                        continue
                    cost = sum(((q[j] - ref[j]) * weights[j]) ** 2 for j in range(6))
                    if cost < best_cost:
                        best, best_cost = q, cost
        if best is None:
            return None
        out = q_warm.copy()
        out[self.index] = np.clip(best, self.lower, self.upper)
        return out


def _check_class(w, o, tol):
    """Raise ModelError unless the axes (w, o at q = 0) form an OPW arm."""

    def fail(why):
        raise ModelError(f"analytic IK: not an ortho-parallel arm with a spherical wrist: {why}")

    def _angle(u, v):  # degrees, for the messages
        return math.degrees(math.atan2(np.linalg.norm(np.cross(u, v)), np.dot(u, v)))

    if abs(np.dot(w[0], w[1])) > tol:
        fail(f"axes 1 and 2 are not perpendicular ({_angle(w[0], w[1]):.6g}°)")
    if np.linalg.norm(np.cross(w[1], w[2])) > tol:
        fail(f"axes 2 and 3 are not parallel ({_angle(w[1], w[2]):.6g}°)")
    if np.linalg.norm(np.cross(w[3], w[4])) < 1e-6:
        fail("axes 4 and 5 are parallel (no spherical wrist)")
    C, p5 = _closest_points(o[3], w[3], o[4], w[4])
    gap45, r = np.linalg.norm(C - p5), o[5] - C
    gap6 = np.linalg.norm(r - np.dot(r, w[5]) * w[5])
    if gap45 > tol or gap6 > tol:
        fail(
            f"axes 4, 5, 6 do not intersect (offset wrist): axes 4-5 are {gap45:.4g} m "
            f"apart, axis 6 passes {gap6:.4g} m from their meeting point"
        )
    for i, j in ((3, 4), (4, 5), (2, 3)):
        if abs(np.dot(w[i], w[j])) > tol:
            fail(f"axes {i + 1} and {j + 1} are not perpendicular ({_angle(w[i], w[j]):.6g}°)")
    if np.linalg.norm(np.cross(w[1], o[2] - o[1])) < tol:
        fail("axes 2 and 3 coincide (c2 = 0)")
    if np.linalg.norm(np.cross(w[2], C - o[2])) < tol:
        fail("the wrist centre lies on axis 3 (a2 = c3 = 0)")
