"""The derivative of a via-point's IK solution with respect to the volume's parameters,
by the implicit function theorem.

Whatever solved it -- the closed form or Drake's InverseKinematics -- the solution q(u)
puts the tool frame at the volume's pose, X_WG(q(u)) = pose(u). Differentiating,
J(q) dq/du = V(u), where J is the tool frame's spatial-velocity Jacobian (Drake's
``CalcJacobianSpatialVelocity``, angular rows first) and V the spatial velocity of the
pose map along u. For a six-joint arm J is square; near a singularity it is
ill-conditioned and dq/du is not a usable derivative (the IK may also switch branch
under a finite step): :func:`ik_tangents` then says so instead of returning it.

A redundant arm's via-point (``robot.redundancy``,
:class:`~drakerelax.volumes.redundant_joint.WithRedundantJoint`) holds joint j at its
last coordinate δ and solves the other joints, so its solution is a function of
(u_volume, δ): with J_rest the 6 × 6 tool Jacobian without column j, a pose coordinate
has dq_j = 0 and J_rest dq_rest = V, and δ has dq_j = 1 and J_rest dq_rest = −J_j (the
tool held still while joint j turns). The conditioning guard is then that of J_rest.

The pose map's own derivative is in closed form for the truncated cone and the pose
ball (:func:`pose_velocities`: the rotation vectors' left Jacobian, and the angular
velocity of the cone's zero-roll frame as its approach axis turns); any other volume type
gets central differences of ``volume.pose`` (a closed-form map, no IK: the step 1e-6
leaves an error near 1e-10 of its scale). tests/test_jacobian.py checks the closed forms
against those differences.
"""

import numpy as np
from numba import njit
from pydrake.multibody.tree import JacobianWrtVariable

from drakerelax.volumes.geometry import cross3

#: A tool Jacobian whose condition number exceeds this is treated as singular.
SINGULAR_CONDITION = 1e8
#: Step of the pose map's central differences, in parameter units (m, rad).
POSE_STEP = 1e-6


def pose_velocity(volume, u, j, step=POSE_STEP):
    """The spatial velocity (ω, v) in W, shape (6,), of ``volume.pose`` along u[j]."""
    u = np.asarray(u, float)
    up, um = u.copy(), u.copy()
    up[j] += step
    um[j] -= step
    X_p, X_m = volume.pose(up), volume.pose(um)
    X_0 = volume.pose(u)
    dR = (X_p.rotation().matrix() - X_m.rotation().matrix()) / (2 * step)
    W = dR @ X_0.rotation().matrix().T  # skew(ω) to first order
    omega = 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
    v = (X_p.translation() - X_m.translation()) / (2 * step)
    return np.concatenate([omega, v])


def _left_jacobian(w):
    """J_l(w): the world angular velocity of exp([w]×) per dw."""
    theta = float(np.linalg.norm(w))
    K = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if theta < 1e-8:
        return np.eye(3) + 0.5 * K
    return (
        np.eye(3)
        + (1 - np.cos(theta)) / theta**2 * K
        + (theta - np.sin(theta)) / theta**3 * (K @ K)
    )


def _cone_velocities(cone, u):
    """(ω, v) per parameter of a truncated cone (dr, tilt_x, tilt_y[, roll])."""
    w = u[1] * cone._e1 + u[2] * cone._e2
    d = cone.pose(u).translation() - cone.apex
    distance = np.linalg.norm(d)
    d = d / distance
    z = -d
    h = cone.x_hint
    x_raw = h - np.dot(h, z) * z
    x = x_raw / np.linalg.norm(x_raw)
    y = cross3(z, x)
    out = [np.concatenate([np.zeros(3), d])]
    Jl = _left_jacobian(w)
    for e in (cone._e1, cone._e2):
        dd = cross3(Jl @ e, d)
        dz = -dd
        dx_raw = -np.dot(h, dz) * z - np.dot(h, z) * dz
        dx = (dx_raw - x * np.dot(x, dx_raw)) / np.linalg.norm(x_raw)
        dy = cross3(dz, x) + cross3(z, dx)
        omega = x * np.dot(dy, z) + y * np.dot(dz, x) + z * np.dot(dx, y)
        out.append(np.concatenate([omega, distance * dd]))
    if cone.num_parameters > 3:
        out.append(np.concatenate([z, np.zeros(3)]))
    return out


def _ball_velocities(ball, u):
    """(ω, v) per parameter of a pose ball (position, tilt, roll)."""
    a, b = ball.R0[:, 0], ball.R0[:, 1]
    Jl = _left_jacobian(u[3] * a + u[4] * b)
    zero = np.zeros(3)
    out = [np.concatenate([zero, e]) for e in np.eye(3)]
    out += [np.concatenate([Jl @ a, zero]), np.concatenate([Jl @ b, zero])]
    out.append(np.concatenate([ball.pose(u).rotation().matrix()[:, 2], zero]))
    return out


def pose_velocities(volume, u, coordinates):
    """The spatial velocities (ω, v) in W of ``volume.pose`` along each u[j], (len, 6)."""
    from drakerelax.volumes import PoseBall, TruncatedCone

    u = np.asarray(u, float)
    if type(volume) is TruncatedCone:
        every = _cone_velocities(volume, u)
    elif type(volume) is PoseBall:
        every = _ball_velocities(volume, u)
    else:
        return np.array([pose_velocity(volume, u, j) for j in coordinates]).reshape(-1, 6)
    return np.array([every[j] for j in coordinates]).reshape(-1, 6)


def tool_jacobian(robot, q):
    """J (6, nq): the tool frame's spatial velocity in W (ω then v) per q̇."""
    plant, W = robot.plant, robot.plant.world_frame()
    plant.SetPositions(robot.context, np.asarray(q, float))
    return plant.CalcJacobianSpatialVelocity(
        robot.context, JacobianWrtVariable.kQDot, robot.tool_frame, np.zeros(3), W, W
    )


def _held(volume, u, coordinates):
    """(the joint held at the volume's last coordinate or None, the volume whose pose map
    moves, its parameters, its coordinates among ``coordinates``, its parameter count)."""
    joint = getattr(volume, "joint_index", None)
    if joint is None:
        return None, volume, u, coordinates, None
    pose, count = volume.volume, volume.volume.num_parameters
    return joint, pose, np.asarray(u, float)[:count], [j for j in coordinates if j < count], count


def _held_rhs(J, joint, V, coordinates, count):
    """The right-hand sides (6, len) of a held-joint via-point in ``coordinates`` order:
    V along a pose coordinate (j < count), −J_j along the joint's own."""
    pose = iter(V)
    return np.array([-J[:, joint] if j >= count else next(pose) for j in coordinates]).T


def _held_solution(dq_rest, joint, coordinates, count):
    """dq (len, nq) from the other joints' dq_rest (len, nq − 1): dq_j = 1 along the
    joint's coordinate, 0 along the pose's."""
    dq = np.insert(dq_rest, joint, 0.0, axis=1)
    dq[[m for m, j in enumerate(coordinates) if j >= count], joint] = 1.0
    return dq


def ik_tangents(robot, volume, u, q, coordinates):
    """dq/du[j] for each j in ``coordinates`` at the IK solution ``q`` of ``volume.pose(u)``
    (for a held redundant joint, of the pose and that joint's value).

    Returns
    -------
    dq : ndarray, shape (len(coordinates), nq), or None
        None when the tool Jacobian (without a held joint's column) is singular there
        (condition > SINGULAR_CONDITION) or not square (a redundant arm with no joint
        held: its IK solution is no function of u alone).
    """
    J = tool_jacobian(robot, q)
    joint, pose, u_pose, pose_coordinates, count = _held(volume, u, coordinates)
    A = J if joint is None else np.delete(J, joint, axis=1)
    if A.shape[0] != A.shape[1]:
        return None
    if not np.linalg.cond(A) < SINGULAR_CONDITION:
        return None
    if joint is None:
        return np.linalg.solve(J, pose_velocities(volume, u, coordinates).T).T
    V = pose_velocities(pose, u_pose, pose_coordinates)
    dq_rest = np.linalg.solve(A, _held_rhs(J, joint, V, coordinates, count)).T
    return _held_solution(dq_rest, joint, coordinates, count)


def _cones_velocities(cones, U):
    """:func:`_cone_velocities` of many cones at once, stacked: (V, 3 or 4, 6)."""
    n = np.array([c.direction for c in cones], float)
    e1, e2 = np.array([c._e1 for c in cones], float), np.array([c._e2 for c in cones], float)
    hint = np.array([c.x_hint for c in cones], float)
    radius = np.array([c.radius for c in cones], float)
    U = np.ascontiguousarray(U, float)
    out = np.zeros((U.shape[0], 4 if U.shape[1] > 3 else 3, 6))
    _cone_kernel(n, e1, e2, hint, radius, U, out)
    return out


@njit(cache=True, error_model="numpy")
def _cone_kernel(n, e1, e2, hint, radius, U, out):
    """The closed form of :func:`_cone_velocities`, cone by cone (compiled: a few dozen
    3-vector operations each, too small for numpy's per-call cost)."""
    for v in range(U.shape[0]):
        w = U[v, 1] * e1[v] + U[v, 2] * e2[v]
        theta = np.sqrt(np.sum(w * w))
        small = theta < 1e-8
        safe = 1.0 if small else theta
        k = w / safe
        cos, sin = np.cos(theta), np.sin(theta)
        # Rodrigues on the nominal direction; the left Jacobian's two coefficients.
        d = n[v] * cos + _cross3(k, n[v]) * sin + k * np.sum(k * n[v]) * (1 - cos)
        a = 0.5 if small else (1 - cos) / safe**2
        b = 1 / 6 if small else (theta - sin) / safe**3
        distance = radius[v] + U[v, 0]
        z = -d
        x_raw = hint[v] - np.sum(hint[v] * z) * z
        x_norm = np.sqrt(np.sum(x_raw * x_raw))
        x = x_raw / x_norm
        y = _cross3(z, x)
        out[v, 0, 3:] = d
        for p in (1, 2):
            e = e1[v] if p == 1 else e2[v]
            we = _cross3(w, e)
            dd = _cross3(e + a * we + b * _cross3(w, we), d)  # J_l(w) e × d
            dz = -dd
            dx_raw = -np.sum(hint[v] * dz) * z - np.sum(hint[v] * z) * dz
            dx = (dx_raw - x * np.sum(x * dx_raw)) / x_norm
            dy = _cross3(dz, x) + _cross3(z, dx)
            out[v, p, :3] = x * np.sum(dy * z) + y * np.sum(dz * x) + z * np.sum(dx * y)
            out[v, p, 3:] = distance * dd
        if out.shape[1] > 3:
            out[v, 3, :3] = z


@njit(cache=True)
def _cross3(a, b):
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def ik_tangents_many(robot, volumes, us, qs, coordinates):
    """:func:`ik_tangents` of many via-points: a list of dq (or None) per via-point.

    The cones of one parameter count are taken together (their closed form stacked)."""
    if not len(volumes):
        return []
    held = [_held(v, u, c) for v, u, c in zip(volumes, us, coordinates)]
    J = np.array([tool_jacobian(robot, q) for q in qs])
    A = [J[m] if h[0] is None else np.delete(J[m], h[0], axis=1) for m, h in enumerate(held)]
    square = np.array([a.shape[0] == a.shape[1] for a in A])
    if not square.any():
        return [None] * len(volumes)
    size = J.shape[1]
    A = np.array([a if ok else np.eye(size) for a, ok in zip(A, square)])
    singular_values = np.linalg.svd(A, compute_uv=False)
    regular = (singular_values[:, -1] * SINGULAR_CONDITION > singular_values[:, 0]) & square
    from drakerelax.volumes import TruncatedCone

    V = [None] * len(volumes)
    groups = {}
    for m, (_, pose, u, pose_coordinates, _) in enumerate(held):
        if type(pose) is TruncatedCone:
            groups.setdefault(pose.num_parameters, []).append(m)
        else:
            V[m] = pose_velocities(pose, u, pose_coordinates)
    for members in groups.values():
        stacked = _cones_velocities([held[m][1] for m in members], [held[m][2] for m in members])
        for row, m in enumerate(members):
            V[m] = stacked[row, held[m][3]]
    # One stacked solve: each via-point's right-hand sides padded to the widest.
    width = max(len(c) for c in coordinates)
    rhs = np.zeros((len(volumes), size, width))
    for m, (joint, _, _, _, count) in enumerate(held):
        if joint is None:
            rhs[m, :, : len(V[m])] = V[m].T
        else:
            rhs[m, :, : len(coordinates[m])] = _held_rhs(J[m], joint, V[m], coordinates[m], count)
    dq = np.linalg.solve(np.where(regular[:, None, None], A, np.eye(size)), rhs)
    out = []
    for m, (joint, _, _, _, count) in enumerate(held):
        dq_m = dq[m, :, : len(coordinates[m])].T
        if regular[m] and joint is not None:
            dq_m = _held_solution(dq_m, joint, coordinates[m], count)
        out.append(dq_m if regular[m] else None)
    return out
