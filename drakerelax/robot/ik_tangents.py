"""The derivative of a via-point's IK solution with respect to the volume's parameters,
by the implicit function theorem.

Whatever solved it -- the closed form or Drake's InverseKinematics -- the solution q(u)
puts the tool frame at the volume's pose, X_WG(q(u)) = pose(u). Differentiating,
J(q) dq/du = V(u), where J is the tool frame's spatial-velocity Jacobian (Drake's
``CalcJacobianSpatialVelocity``, angular rows first) and V the spatial velocity of the
pose map along u. For a six-joint arm J is square; near a singularity it is
ill-conditioned and dq/du is not a usable derivative (the IK may also switch branch
under a finite step): :func:`ik_tangents` then says so instead of returning it.

The pose map's own derivative is taken by central differences of ``volume.pose`` (a
closed-form map, no IK: the step 1e-6 leaves an error near 1e-10 of its scale), so every
volume type -- truncated cone, pose ball, fixed pose, and any added later -- has one.
"""

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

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


def tool_jacobian(robot, q):
    """J (6, nq): the tool frame's spatial velocity in W (ω then v) per q̇."""
    plant, W = robot.plant, robot.plant.world_frame()
    plant.SetPositions(robot.context, np.asarray(q, float))
    return plant.CalcJacobianSpatialVelocity(
        robot.context, JacobianWrtVariable.kQDot, robot.tool_frame, np.zeros(3), W, W
    )


def ik_tangents(robot, volume, u, q, coordinates):
    """dq/du[j] for each j in ``coordinates`` at the IK solution ``q`` of ``volume.pose(u)``.

    Returns
    -------
    dq : ndarray, shape (len(coordinates), nq), or None
        None when the tool Jacobian is singular there (condition > SINGULAR_CONDITION)
        or not square (a redundant arm: its IK solution is no function of u alone).
    """
    J = tool_jacobian(robot, q)
    if J.shape[0] != J.shape[1]:
        return None
    if not np.linalg.cond(J) < SINGULAR_CONDITION:
        return None
    V = np.column_stack([pose_velocity(volume, u, j) for j in coordinates])
    return np.linalg.solve(J, V).T
