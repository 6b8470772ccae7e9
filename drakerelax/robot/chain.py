"""Batched forward kinematics of a serial chain, read from a finalised Drake plant.

The trajectory builder needs the tool pose on dense grids of thousands of
configurations, where one ``CalcRelativeTransform`` per configuration costs more than
the whole rest of an evaluation. So, for the common case of a serial chain of revolute,
prismatic and fixed joints between world and tool, :func:`serial_chain` reads the very
same chain -- joint frames, axes and fixed offsets -- from the plant and
:func:`chain_poses` evaluates it as batched numpy products; :func:`chain_positions`,
the tool point alone (all the arc length needs), runs in the compiled loop of
:mod:`chain_kernel`. The test suite checks both against the plant's own forward
kinematics.
"""

import numpy as np


def joint_path(plant, body, from_body=None):
    """The joints from the world (or from ``from_body``) to ``body``, as ``[(joint,
    forward), ...]`` in that order, or None when the two are not connected.

    A joint may be walked from child to parent (``forward`` False): a URDF's ``base``
    link is the *child* of ``base_link`` (ROS-Industrial's ``base_link-base`` fixed
    joint), so welding ``base`` to the world puts that weld the other way round on the
    path from the world to the arm. The bodies form a tree, so the path is unique.
    """
    neighbours = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        parent, child = int(joint.parent_body().index()), int(joint.child_body().index())
        neighbours.setdefault(parent, []).append((joint, child, True))
        neighbours.setdefault(child, []).append((joint, parent, False))
    start = int((from_body or plant.world_body()).index())
    goal = int(body.index())
    reached = {start: None}  # body -> (previous body, joint, forward)
    frontier = [start]
    while frontier and goal not in reached:
        following = []
        for b in frontier:
            for joint, other, forward in neighbours.get(b, ()):
                if other not in reached:
                    reached[other] = (b, joint, forward)
                    following.append(other)
        frontier = following
    if goal not in reached:
        return None
    path, b = [], goal
    while reached[b] is not None:
        b, joint, forward = reached[b][0], reached[b][1], reached[b][2]
        path.append((joint, forward))
    return path[::-1]


def serial_chain(plant, tool_frame, from_body=None):
    """The joints from the world (or from ``from_body``) to ``tool_frame`` as numpy data,
    or None when a joint on the way is neither revolute, prismatic nor fixed.

    Each element is ``(kind, R, p, axis, index)``: a fixed transform (R, p) followed
    by a revolute ("R") or prismatic ("P") motion about/along ``axis`` driven by
    ``q[index]``; kind "F" is a fixed transform only. Joints walked from child to parent
    (:func:`joint_path`) enter inverted.
    """
    path = joint_path(plant, tool_frame.body(), from_body)
    if path is None:
        return None
    chain = []
    for joint, forward in path:
        X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
        X_CM = joint.frame_on_child().GetFixedPoseInBodyFrame()
        kind = joint.type_name()
        if kind == "weld":
            X = X_PF.multiply(joint.X_FM()).multiply(X_CM.inverse())
            X = X if forward else X.inverse()
            chain.append(("F", X.rotation().matrix(), X.translation(), None, -1))
            continue
        if kind == "revolute":
            axis, letter = joint.revolute_axis(), "R"
        elif kind == "prismatic":
            axis, letter = joint.translation_axis(), "P"
        else:
            return None
        # Child to parent: X_CP = X_CM · M(q)⁻¹ · X_FP, and M(q)⁻¹ is the motion about
        # (along) the negated axis, in M's frame, whose axis components equal F's.
        X_in, X_out = (X_PF, X_CM.inverse()) if forward else (X_CM, X_PF.inverse())
        sign = 1.0 if forward else -1.0
        chain.append(
            (
                letter,
                X_in.rotation().matrix(),
                X_in.translation(),
                sign * np.asarray(axis, float),
                joint.position_start(),
            )
        )
        chain.append(("F", X_out.rotation().matrix(), X_out.translation(), None, -1))
    X_BG = tool_frame.GetFixedPoseInBodyFrame()
    chain.append(("F", X_BG.rotation().matrix(), X_BG.translation(), None, -1))
    return _merge_fixed(chain)


def chain_poses(chain, Q):
    """Poses (R (N, 3, 3), p (N, 3)) at the end of ``chain`` for configurations Q (N, nq)."""
    # Work in (3, 3, N) and (3, N) layouts: every matrix entry is one contiguous
    # array over the configurations, so each step is a few vector operations.
    n = Q.shape[0]
    R = np.broadcast_to(np.eye(3)[:, :, None], (3, 3, n))
    p = np.zeros((3, n))
    for kind, R_fixed, p_fixed, axis, index in chain:
        if np.any(p_fixed):
            p = p + np.einsum("ijn,j->in", R, p_fixed)
        if not np.array_equal(R_fixed, np.eye(3)):
            R = np.einsum("ijn,jk->ikn", R, R_fixed)
        if kind == "R":
            R = _rotate_about(R, axis, Q[:, index])
        elif kind == "P":
            p = p + np.einsum("ijn,j->in", R, axis) * Q[:, index]
    return np.moveaxis(R, 2, 0), p.T


def _merge_fixed(chain):
    """Fold consecutive fixed transforms into one, so each joint costs two products."""
    merged = []
    for kind, R, p, axis, index in chain:
        if merged and merged[-1][0] == "F":
            _, R0, p0, _, _ = merged[-1]
            merged[-1] = ("F", R0 @ R, p0 + R0 @ p, None, -1)
            if kind != "F":
                merged[-1] = (kind, merged[-1][1], merged[-1][2], axis, index)
        else:
            merged.append((kind, R, p, axis, index))
    return merged


def _rotate_about(R, axis, angles):
    """R · Rot(axis, angle) for N frames given as R of shape (3, 3, N).

    Joint axes are nearly always a coordinate axis of the joint frame; then the product
    only mixes two columns of R, which is several times faster than a batched matmul.
    """
    k = int(np.argmax(np.abs(axis)))
    if abs(abs(axis[k]) - 1.0) < 1e-15:
        angles = angles * np.sign(axis[k])
        i, j = (k + 1) % 3, (k + 2) % 3
        c, s = np.cos(angles), np.sin(angles)
        out = np.empty((3, 3, R.shape[2]))
        out[:, k] = R[:, k]
        out[:, i] = c * R[:, i] + s * R[:, j]
        out[:, j] = c * R[:, j] - s * R[:, i]
        return out
    return np.einsum("ijn,njk->ikn", R, _axis_angle_matrices(axis, angles))


def _axis_angle_matrices(axis, angles):
    """Rotation matrices about a unit ``axis`` for each angle (Rodrigues), shape (N, 3, 3)."""
    x, y, z = axis / np.linalg.norm(axis)
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    s = np.sin(angles)[:, None, None]
    c = np.cos(angles)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def position_steps(chain):
    """``chain`` encoded for :func:`chain_positions`: the steps that carry the tool point
    to the world, last joint first, as the arrays of :func:`chain_kernel.positions`
    (motion, coordinate, joint, axis, R, p); R is the identity and p zero where a step
    has no fixed transform."""
    from drakerelax.robot import chain_kernel as kernel  # numba: imported when first needed

    count = len(chain)
    motion = np.full(count, kernel.FIXED, np.int64)
    coordinate = np.zeros(count, np.int64)
    joint = np.zeros(count, np.int64)
    axes = np.zeros((count, 3))
    for s, (kind, _, _, axis, index) in enumerate(reversed(chain)):
        if kind == "F":
            continue
        joint[s], axes[s] = index, axis
        k = int(np.argmax(np.abs(axis)))
        if kind == "P":
            motion[s] = kernel.ALONG_AXIS
        elif abs(abs(axis[k]) - 1.0) < 1e-15:
            motion[s], coordinate[s] = kernel.ABOUT_COORDINATE_AXIS, k
        else:
            motion[s], axes[s] = kernel.ABOUT_AXIS, axis / np.linalg.norm(axis)
    R = np.ascontiguousarray([step[1] for step in reversed(chain)], float)
    p = np.ascontiguousarray([step[2] for step in reversed(chain)], float)
    return motion, coordinate, joint, axes, R, p


def chain_positions(steps, Q):
    """Positions p (N, 3) of the chain's end for configurations Q (N, nq).

    Only the point is carried, from the tool back to the world (p ← R_fixed (M(q) p) +
    p_fixed, last joint first), so no rotation matrix is ever formed; ``steps`` is
    :func:`position_steps`' encoding.
    """
    from drakerelax.robot import chain_kernel as kernel

    Q = np.ascontiguousarray(Q, float)
    out = np.empty((Q.shape[0], 3))
    kernel.positions(*steps, Q, out)
    return out
