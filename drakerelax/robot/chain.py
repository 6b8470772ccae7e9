"""Batched forward kinematics of a serial chain, read from a finalised Drake plant.

The trajectory builder needs the tool pose on dense grids of thousands of
configurations, where one ``CalcRelativeTransform`` per configuration costs more than
the whole rest of an evaluation. So, for the common case of a serial chain of revolute,
prismatic and fixed joints between world and tool, :func:`serial_chain` reads the very
same chain -- joint frames, axes and fixed offsets -- from the plant and
:func:`chain_poses` evaluates it as batched numpy products. The test suite checks it
against the plant's own forward kinematics.
"""

import numpy as np


def serial_chain(plant, tool_frame, from_body=None):
    """The joints from the world (or from ``from_body``, an ancestor) to ``tool_frame`` as
    numpy data, or None when not serial.

    Each element is ``(kind, R, p, axis, index)``: a fixed transform (R, p) followed
    by a revolute ("R") or prismatic ("P") motion about/along ``axis`` driven by
    ``q[index]``; kind "F" is a fixed transform only.
    """
    parent_joint = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        parent_joint[int(joint.child_body().index())] = joint
    world = int((from_body or plant.world_body()).index())
    body = tool_frame.body()
    joints = []
    while int(body.index()) != world:
        joint = parent_joint.get(int(body.index()))
        if joint is None:
            return None
        joints.append(joint)
        body = joint.parent_body()
    chain = []
    for joint in reversed(joints):
        X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
        X_CM = joint.frame_on_child().GetFixedPoseInBodyFrame()
        kind = joint.type_name()
        if kind == "weld":
            X = X_PF.multiply(joint.X_FM()).multiply(X_CM.inverse())
            chain.append(("F", X.rotation().matrix(), X.translation(), None, -1))
            continue
        if kind == "revolute":
            axis, letter = joint.revolute_axis(), "R"
        elif kind == "prismatic":
            axis, letter = joint.translation_axis(), "P"
        else:
            return None
        chain.append(
            (
                letter,
                X_PF.rotation().matrix(),
                X_PF.translation(),
                np.asarray(axis, float),
                joint.position_start(),
            )
        )
        X_MC = X_CM.inverse()
        chain.append(("F", X_MC.rotation().matrix(), X_MC.translation(), None, -1))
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
    """``chain`` turned into the steps that carry the tool point to the world, last joint
    first, for :func:`chain_positions`: ``(motion, R, p)`` each, where motion is None,
    ``("R", k, sign, index)`` (a coordinate axis), ``("A", axis, index)`` (any other
    revolute axis) or ``("P", axis, index)``, and R (None: identity) and p (None: zero)
    the fixed transform applied after it."""
    steps = []
    for kind, R, p, axis, index in reversed(chain):
        motion = None
        if kind == "R":
            k = int(np.argmax(np.abs(axis)))
            if abs(abs(axis[k]) - 1.0) < 1e-15:
                motion = ("R", k, float(np.sign(axis[k])), index)
            else:
                motion = ("A", axis / np.linalg.norm(axis), index)
        elif kind == "P":
            motion = ("P", axis, index)
        R = None if np.array_equal(R, np.eye(3)) else R
        p = None if not np.any(p) else p
        steps.append((motion, R, p))
    return steps


def chain_positions(steps, Q):
    """Positions p (N, 3) of the chain's end for configurations Q (N, nq).

    Only the point is carried, from the tool back to the world (p ← R_fixed (M(q) p) +
    p_fixed, last joint first), so each joint costs a few vector operations on (N,)
    arrays and no rotation matrix is ever formed.
    """
    QT = np.ascontiguousarray(np.asarray(Q, float).T)
    n = QT.shape[1]
    v = [0.0, 0.0, 0.0]  # scalars until a joint makes them depend on q
    for motion, R, p in steps:
        if motion is not None and motion[0] == "R":
            _, k, sign, index = motion
            angle = QT[index] if sign > 0 else -QT[index]
            c, s = np.cos(angle), np.sin(angle)
            i, j = (k + 1) % 3, (k + 2) % 3
            v[i], v[j] = c * v[i] - s * v[j], s * v[i] + c * v[j]
        elif motion is not None and motion[0] == "A":
            _, a, index = motion
            c, s = np.cos(QT[index]), np.sin(QT[index])
            dot = a[0] * v[0] + a[1] * v[1] + a[2] * v[2]
            cross = (
                a[1] * v[2] - a[2] * v[1],
                a[2] * v[0] - a[0] * v[2],
                a[0] * v[1] - a[1] * v[0],
            )
            v = [v[r] * c + cross[r] * s + a[r] * dot * (1.0 - c) for r in range(3)]
        elif motion is not None:
            _, a, index = motion
            v = [v[r] + a[r] * QT[index] if a[r] else v[r] for r in range(3)]
        if R is not None:
            v = [_row(R[r], v) for r in range(3)]
        if p is not None:
            v = [v[r] + p[r] if p[r] else v[r] for r in range(3)]
    out = np.empty((n, 3))
    for r in range(3):
        out[:, r] = v[r]
    return out


def _row(coefficients, v):
    """coefficients · v, skipping zero coefficients (fixed rotations are often a
    permutation of the axes)."""
    total = 0.0
    for a, x in zip(coefficients, v):
        if a == 1.0:
            total = total + x
        elif a == -1.0:
            total = total - x
        elif a != 0.0:
            total = total + a * x
    return total
