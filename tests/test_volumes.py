"""Via-volumes: membership re-derived in the test from the DESIGN.md table.

Every check here computes distances, angles and rolls with plain numpy from the
volume's defining data (the values passed to its constructor), never from the
volume's own bookkeeping.
"""

import math

import numpy as np
import pytest
from conftest import UR5E_Q
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

import drakerelax as dr

TOL_M, TOL_RAD = 1e-5, 1e-4  # DESIGN.md membership tolerance

# ----------------------------------------------------------------------------- helpers


def angle(a, b):
    a = np.asarray(a, float) / np.linalg.norm(a)
    b = np.asarray(b, float) / np.linalg.norm(b)
    return math.atan2(np.linalg.norm(np.cross(a, b)), float(a @ b))


def rodrigues(axis, theta):
    axis = np.asarray(axis, float)
    axis = axis / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(theta) * K + (1 - math.cos(theta)) * K @ K


def rot_z(theta):
    return rodrigues([0, 0, 1], theta)


def rpy_matrix(rpy_deg):
    """R = Rz(yaw) Ry(pitch) Rx(roll) (Drake's RollPitchYaw convention)."""
    r, p, y = np.radians(rpy_deg)
    return rodrigues([0, 0, 1], y) @ rodrigues([0, 1, 0], p) @ rodrigues([1, 0, 0], r)


def smallest_rotation(a, b):
    a = np.asarray(a, float) / np.linalg.norm(a)
    b = np.asarray(b, float) / np.linalg.norm(b)
    axis = np.cross(a, b)
    if np.linalg.norm(axis) < 1e-15:
        return np.eye(3)
    return rodrigues(axis, angle(a, b))


def roll_from(R_reference, R):
    """Signed angle from the reference x axis to R's x axis, about the common z axis."""
    return math.atan2(R[:, 0] @ R_reference[:, 1], R[:, 0] @ R_reference[:, 0])


def as_matrices(X):
    return X.rotation().matrix(), X.translation()


def make_pose(R, p):
    return RigidTransform(RotationMatrix(R), np.asarray(p, float))


class Cone:
    """A truncated cone's defining data and the DESIGN.md membership test."""

    def __init__(self, apex, nominal, delta, alpha_deg, x_hint=(1, 0, 0), beta_deg=0.0):
        self.apex, self.nominal = np.asarray(apex, float), np.asarray(nominal, float)
        self.delta, self.alpha = delta, math.radians(alpha_deg)
        self.x_hint, self.beta = np.asarray(x_hint, float), math.radians(beta_deg)
        self.r0 = np.linalg.norm(self.nominal - self.apex)

    def zero_roll_frame(self, p):
        z = (self.apex - p) / np.linalg.norm(self.apex - p)
        x = self.x_hint - (self.x_hint @ z) * z
        x /= np.linalg.norm(x)
        return np.column_stack([x, np.cross(z, x), z])

    def inside(self, R, p, tol_m=TOL_M, tol_rad=TOL_RAD):
        d = np.linalg.norm(p - self.apex)
        if not self.r0 - self.delta - tol_m <= d <= self.r0 + self.delta + tol_m:
            return False
        if angle(p - self.apex, self.nominal - self.apex) > self.alpha + tol_rad:
            return False
        if angle(R[:, 2], self.apex - p) > tol_rad:
            return False
        return abs(roll_from(self.zero_roll_frame(p), R)) <= self.beta + tol_rad

    def position(self, distance, tilt, azimuth):
        """The point at ``distance`` from the apex, ``tilt`` from the nominal direction."""
        n = (self.nominal - self.apex) / self.r0
        e1 = np.cross(n, [0.3, 0.5, 0.7])
        e1 /= np.linalg.norm(e1)
        axis = math.cos(azimuth) * e1 + math.sin(azimuth) * np.cross(n, e1)
        return self.apex + distance * rodrigues(axis, tilt) @ n


class Ball:
    """A pose ball's defining data and the DESIGN.md membership test."""

    def __init__(self, position, rpy_deg, radius, alpha_deg, beta_deg):
        self.p0, self.R0 = np.asarray(position, float), rpy_matrix(rpy_deg)
        self.radius, self.alpha, self.beta = radius, math.radians(alpha_deg), beta_deg
        self.roll_free = beta_deg >= 180

    def inside(self, R, p, tol_m=TOL_M, tol_rad=TOL_RAD):
        if np.linalg.norm(p - self.p0) > self.radius + tol_m:
            return False
        if angle(R[:, 2], self.R0[:, 2]) > self.alpha + tol_rad:
            return False
        if self.roll_free:
            return True
        reference = smallest_rotation(self.R0[:, 2], R[:, 2]) @ self.R0
        return abs(roll_from(reference, R)) <= math.radians(self.beta) + tol_rad


def fixed_inside(R0, p0, R, p, tol_m=TOL_M, tol_rad=TOL_RAD):
    # ‖R − R0‖_F = 2√2 sin(θ/2) for the rotation angle θ of R0ᵀR.
    theta = 2 * math.asin(min(1.0, np.linalg.norm(R - R0) / (2 * math.sqrt(2))))
    return np.linalg.norm(p - p0) <= tol_m and theta <= tol_rad


def random_u(volume, rng, n):
    return [volume.project(rng.uniform(volume.lower, volume.upper)) for _ in range(n)]


def arc_cone(k):
    """Cone k of the case-A arc, from the scenario's own numbers (not from the package)."""
    theta = math.radians(-100 + 10 * k)
    iso = np.array([1.7, 0.0, 1.0])
    return Cone(iso, iso + 0.75 * np.array([0.0, math.sin(theta), -math.cos(theta)]), 0.02, 6.0)


@pytest.fixture(scope="module")
def ur5e_nominal(ur5e):
    """A reachable UR5e tool pose (FK by the plant) and its rpy in degrees."""
    R, p = as_matrices(ur5e.tool_pose(UR5E_Q))
    rpy_deg = np.degrees(RollPitchYaw(RotationMatrix(R)).vector())
    np.testing.assert_allclose(rpy_matrix(rpy_deg), R, atol=1e-12)  # convention check
    return R, p, rpy_deg


def ball_cases(rpy_deg, p):
    return {
        "finite_roll": (
            dr.PoseBall(p, rpy_deg, 0.02, 10.0, 15.0),
            Ball(p, rpy_deg, 0.02, 10.0, 15.0),
        ),
        "roll_free": (
            dr.PoseBall(p, rpy_deg, 0.02, 10.0, 180.0),
            Ball(p, rpy_deg, 0.02, 10.0, 180.0),
        ),
    }


# ----------------------------------------------------------------------- truncated cone


def test_arc_volumes_are_the_case_a_cones(arc_volumes):
    assert len(arc_volumes) == 21
    for k, volume in enumerate(arc_volumes):
        assert isinstance(volume, dr.TruncatedCone)
        R, p = as_matrices(volume.nominal_pose)
        cone = arc_cone(k)
        np.testing.assert_allclose(p, cone.nominal, atol=1e-12)
        assert cone.inside(R, p, tol_m=1e-12, tol_rad=1e-9)


@pytest.mark.parametrize("beta_deg", [0.0, 10.0])
def test_cone_pose_inside(arc_volumes, beta_deg):
    rng = np.random.default_rng(0)
    for k in (0, 7, 20):
        cone = arc_cone(k)
        volume = (
            arc_volumes[k]
            if beta_deg == 0
            else dr.TruncatedCone(cone.apex, cone.nominal, 0.02, 6.0, roll_tolerance_deg=beta_deg)
        )
        cone.beta = math.radians(beta_deg)
        assert volume.num_parameters == (3 if beta_deg == 0 else 4)
        for u in random_u(volume, rng, 20) + [volume.lower, volume.upper]:
            u = volume.project(u)
            R, p = as_matrices(volume.pose(u))
            assert cone.inside(R, p), u
            assert volume.contains(volume.pose(u))
            # The parameterisation (docstring): dr is the change of distance, |tilt| the angle.
            assert np.linalg.norm(p - cone.apex) - cone.r0 == pytest.approx(u[0], abs=1e-12)
            assert angle(p - cone.apex, cone.nominal - cone.apex) == pytest.approx(
                math.hypot(u[1], u[2]), abs=1e-9
            )
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
            assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("beta_deg", [0.0, 10.0])
def test_cone_rejects_poses_just_outside(beta_deg):
    cone = arc_cone(4)
    cone.beta = math.radians(beta_deg)
    volume = dr.TruncatedCone(cone.apex, cone.nominal, 0.02, 6.0, roll_tolerance_deg=beta_deg)
    rng = np.random.default_rng(0)
    for azimuth in rng.uniform(-math.pi, math.pi, 4):
        tilt_inside = rng.uniform(0, cone.alpha)
        # Each candidate: (R, p) built in the test, with the expected verdict.
        candidates = []
        for d in (cone.r0 - cone.delta - 1e-4, cone.r0 + cone.delta + 1e-4):
            p = cone.position(d, tilt_inside, azimuth)
            candidates.append((cone.zero_roll_frame(p), p, False))
        for d in (cone.r0 - cone.delta + 1e-6, cone.r0 + cone.delta - 1e-6):
            p = cone.position(d, tilt_inside, azimuth)
            candidates.append((cone.zero_roll_frame(p), p, True))
        p = cone.position(cone.r0, cone.alpha + 1e-3, azimuth)
        candidates.append((cone.zero_roll_frame(p), p, False))
        p = cone.position(cone.r0, cone.alpha - 1e-6, azimuth)
        candidates.append((cone.zero_roll_frame(p), p, True))
        p = cone.position(cone.r0 + 0.01, tilt_inside, azimuth)
        R = cone.zero_roll_frame(p)
        off_axis = rng.normal(size=3)
        off_axis -= (off_axis @ R[:, 2]) * R[:, 2]
        candidates.append((rodrigues(off_axis, 1e-3) @ R, p, False))  # gaze off the apex
        candidates.append((R @ rot_z(cone.beta + 1e-3), p, False))  # roll beyond
        candidates.append((R @ rot_z(-cone.beta - 1e-3), p, False))
        if beta_deg > 0:
            candidates.append((R @ rot_z(cone.beta - 1e-6), p, True))
        for R_c, p_c, expected in candidates:
            assert cone.inside(R_c, p_c) == expected  # the test's own geometry
            assert volume.contains(make_pose(R_c, p_c)) == expected


# ---------------------------------------------------------------------------- pose ball


@pytest.mark.parametrize("case", ["finite_roll", "roll_free"])
def test_pose_ball_pose_inside(ur5e_nominal, case):
    _, p0, rpy_deg = ur5e_nominal
    volume, ball = ball_cases(rpy_deg, p0)[case]
    rng = np.random.default_rng(0)
    for u in random_u(volume, rng, 40) + [volume.project(volume.upper)]:
        R, p = as_matrices(volume.pose(u))
        assert ball.inside(R, p), u
        assert volume.contains(volume.pose(u))


@pytest.mark.parametrize("case", ["finite_roll", "roll_free"])
def test_pose_ball_rejects_poses_just_outside(ur5e_nominal, case):
    _, p0, rpy_deg = ur5e_nominal
    volume, ball = ball_cases(rpy_deg, p0)[case]
    R0 = ball.R0
    rng = np.random.default_rng(0)
    for _ in range(4):
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        tilt_axis = np.cross(R0[:, 2], rng.normal(size=3))
        candidates = [
            (R0, p0 + (ball.radius + 1e-4) * direction, False),
            (R0, p0 + (ball.radius - 1e-6) * direction, True),
            (rodrigues(tilt_axis, ball.alpha + 1e-3) @ R0, p0, False),
            (rodrigues(tilt_axis, ball.alpha - 1e-6) @ R0, p0, True),
        ]
        tilted = rodrigues(tilt_axis, 0.5 * ball.alpha) @ R0
        if ball.roll_free:
            for roll in (math.pi - 1e-3, -2.5, 1.7):
                candidates.append((tilted @ rot_z(roll), p0, True))
        else:
            beta = math.radians(ball.beta)
            candidates += [
                (tilted @ rot_z(beta + 1e-3), p0, False),
                (tilted @ rot_z(-beta - 1e-3), p0, False),
                (tilted @ rot_z(beta - 1e-6), p0, True),
            ]
        for R_c, p_c, expected in candidates:
            assert ball.inside(R_c, p_c) == expected
            assert volume.contains(make_pose(R_c, p_c)) == expected


# --------------------------------------------------------------------------- fixed pose


def test_fixed_pose(ur5e_nominal):
    R0, p0, rpy_deg = ur5e_nominal
    volume = dr.FixedPose(p0, rpy_deg)
    R, p = as_matrices(volume.pose(np.zeros(0)))
    assert fixed_inside(R0, p0, R, p, tol_m=1e-12, tol_rad=1e-9)
    assert volume.contains(volume.pose(np.zeros(0)))
    assert volume.num_parameters == 0
    rng = np.random.default_rng(0)
    for _ in range(4):
        axis = rng.normal(size=3)
        for R_c, p_c, expected in [
            (R0, p0 + 1e-4 * axis / np.linalg.norm(axis), False),
            (R0, p0 + 5e-6 * axis / np.linalg.norm(axis), True),
            (rodrigues(axis, 1e-3) @ R0, p0, False),
            (rodrigues(axis, 5e-5) @ R0, p0, True),
        ]:
            assert fixed_inside(R0, p0, R_c, p_c) == expected
            assert volume.contains(make_pose(R_c, p_c)) == expected


# ------------------------------------------------------------------------------ project


def test_project_maps_into_the_parameter_set(arc_volumes, ur5e_nominal):
    _, p0, rpy_deg = ur5e_nominal
    cone_roll = dr.TruncatedCone([1.7, 0, 1], [1.7, 0, 0.25], 0.02, 6.0, roll_tolerance_deg=10)
    rng = np.random.default_rng(0)
    volumes = [arc_volumes[3], cone_roll] + [v for v, _ in ball_cases(rpy_deg, p0).values()]
    for volume in volumes:
        for _ in range(200):
            u = rng.normal(scale=3 * np.maximum(volume.upper, 1e-3))
            v = volume.project(u)
            assert np.all(v >= volume.lower - 1e-15) and np.all(v <= volume.upper + 1e-15)
            if isinstance(volume, dr.TruncatedCone):
                assert math.hypot(v[1], v[2]) <= math.radians(6.0) * (1 + 1e-12)
            else:
                assert np.linalg.norm(v[:3]) <= 0.02 * (1 + 1e-12)
                assert math.hypot(v[3], v[4]) <= math.radians(10.0) * (1 + 1e-12)
            np.testing.assert_allclose(volume.project(v), v, atol=1e-15)  # idempotent
        inside = volume.project(0.3 * volume.upper)
        np.testing.assert_array_equal(volume.project(inside), inside)


def test_project_is_the_nearest_point(arc_volumes):
    volume = arc_volumes[0]
    alpha = math.radians(6.0)
    u = np.array([0.0, 3 * alpha, alpha])
    v = volume.project(u)
    nearest = np.array([0.0, 3, 1]) * alpha / math.sqrt(10)  # radial projection on the disk
    assert np.linalg.norm(u - v) <= np.linalg.norm(u - nearest) + 1e-12


# ----------------------------------------------------------------------------------- IK


def test_cone_ik_puts_the_tool_inside(carm, arc_volumes, via_q):
    rng = np.random.default_rng(0)
    plant, context = carm.plant, carm.plant.CreateDefaultContext()
    for k in (0, 9, 20):
        volume, cone = arc_volumes[k], arc_cone(k)
        for u in random_u(volume, rng, 2) + [volume.project([0.02, 1.0, -1.0])]:
            q = dr.solve_via_point(carm, volume, u, via_q[k], k)
            plant.SetPositions(context, q)
            X = plant.CalcRelativeTransform(context, plant.world_frame(), carm.tool_frame)
            R, p = as_matrices(X)
            assert cone.inside(R, p), (k, u)
            R_t, p_t = as_matrices(volume.pose(u))  # and at the requested pose
            assert np.linalg.norm(p - p_t) <= TOL_M
            assert fixed_inside(R_t, p_t, R, p)
            assert np.all(q >= carm.position_lower) and np.all(q <= carm.position_upper)


@pytest.mark.parametrize("case", ["finite_roll", "roll_free", "fixed"])
def test_pose_ball_and_fixed_ik_put_the_tool_inside(ur5e, ur5e_nominal, case):
    R0, p0, rpy_deg = ur5e_nominal
    rng = np.random.default_rng(0)
    if case == "fixed":
        volume, inside, us = dr.FixedPose(p0, rpy_deg), None, [np.zeros(0)]
    else:
        volume, ball = ball_cases(rpy_deg, p0)[case]
        inside = ball.inside
        us = random_u(volume, rng, 3) + [volume.project(volume.upper)]
    plant, context = ur5e.plant, ur5e.plant.CreateDefaultContext()
    for u in us:
        q_init = UR5E_Q + rng.normal(scale=0.05, size=6)
        q = dr.solve_via_point(ur5e, volume, u, q_init, 0)
        plant.SetPositions(context, q)
        R, p = as_matrices(
            plant.CalcRelativeTransform(context, plant.world_frame(), ur5e.tool_frame)
        )
        if inside is None:
            assert fixed_inside(R0, p0, R, p)
        else:
            assert inside(R, p), u
        R_t, p_t = as_matrices(volume.pose(u))
        assert fixed_inside(R_t, p_t, R, p)


def test_roll_free_ik_far_from_the_warm_start(ur5e, ur5e_nominal):
    R0, p0, rpy_deg = ur5e_nominal
    volume, ball = ball_cases(rpy_deg, p0)["roll_free"]
    u = np.zeros(6)
    u[5] = 3.0
    # Reachable: wrist_3 (about tool0's z) turned by ±3 rad, well inside its ±2π limits.
    R_t, p_t = as_matrices(volume.pose(u))
    reached = []
    for sign in (+1, -1):
        q = UR5E_Q + np.array([0, 0, 0, 0, 0, sign * 3.0])
        R, p = as_matrices(ur5e.tool_pose(q))
        reached.append(fixed_inside(R_t, p_t, R, p))
    assert any(reached)
    q = dr.solve_via_point(ur5e, volume, u, UR5E_Q, 0)
    R, p = as_matrices(ur5e.tool_pose(q))
    assert ball.inside(R, p) and fixed_inside(R_t, p_t, R, p)


# ---------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("delta", [0.0, -0.01])
def test_non_positive_distance_tolerance(delta):
    with pytest.raises(dr.DrakeRelaxError, match="distance_tolerance"):
        dr.TruncatedCone([1.7, 0, 1], [1.7, 0, 0.25], delta, 6.0)


def test_unreachable_via_pose_names_the_via_point(ur5e, ur5e_nominal):
    R0, p0, rpy_deg = ur5e_nominal
    far = dr.FixedPose(p0 + np.array([5.0, 0.0, 0.0]), rpy_deg)
    with pytest.raises(dr.IKError, match="via-point 3") as info:
        dr.solve_via_point(ur5e, far, np.zeros(0), UR5E_Q, 3)
    assert info.value.index == 3
