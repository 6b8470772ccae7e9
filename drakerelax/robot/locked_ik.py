"""Closed-form IK of a 7-joint arm with its redundant joint locked at a given value.

When the locked joint comes first in the chain (a turntable or tilting base under a
six-axis arm) or last (a roll after the flange), the other six move as a rigid OPW arm
whose base (or tool) is turned by the locked joint: the target is mapped through that
joint's rotation and :class:`~drakerelax.robot.OrthoParallelIK`, read from the plant with
the locked joint at 0, solves the rest. A locked joint between the six changes the
arm's own geometry with its value (the elbow joint of an LBR iiwa), which no OPW arm
has: :func:`locked_joint_ik` then says why, and Drake's IK solves with the joint pinned.
"""

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from drakerelax.errors import ModelError
from drakerelax.robot.analytic_ik import GEOMETRY_TOL, OrthoParallelIK, _chain_joints


class LockedJointIK:
    """All-but-one-joint closed form: :meth:`nearest` as OrthoParallelIK's, the locked
    joint at ``q_warm``'s value."""

    def __init__(self, robot, locked, joints, first):
        self.arm = OrthoParallelIK(robot, joints, GEOMETRY_TOL)
        self.index = int(locked.position_start())
        self.first = first
        plant = robot.plant
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, np.zeros(plant.num_positions()))
        X_WJ = locked.frame_on_parent().CalcPoseInWorld(context)  # the joint frame, q = 0
        axis = np.asarray(locked.revolute_axis(), float)
        self._axis = axis / np.linalg.norm(axis)
        if first:
            self._X_J = X_WJ  # the joint frame in the world
        else:  # in the tool frame G, fixed (the joint is distal to every other)
            self._X_J = robot.tool_frame.CalcPoseInWorld(context).inverse().multiply(X_WJ)

    def _turn(self, theta):
        """The joint's motion by theta as seen from its reference frame (world or G)."""
        from pydrake.common.eigen_geometry import AngleAxis

        R = RotationMatrix(AngleAxis(theta, self._axis))
        return self._X_J.multiply(RigidTransform(R)).multiply(self._X_J.inverse())

    def nearest(self, X_WG, q_warm):
        """The configuration nearest ``q_warm`` reaching ``X_WG`` with the locked joint at
        ``q_warm``'s value, or None."""
        theta = float(q_warm[self.index])
        turn = self._turn(theta)
        target = turn.inverse().multiply(X_WG) if self.first else X_WG.multiply(turn.inverse())
        return self.arm.nearest(target, q_warm)


def locked_joint_ik(robot, joint_index):
    """The :class:`LockedJointIK` of ``robot`` with the joint at position ``joint_index``
    locked; ModelError (one line, why) when the other six do not form an OPW arm."""
    plant = robot.plant
    if plant.num_positions() != 7:
        raise ModelError(
            f"analytic IK: the plant has {plant.num_positions()} positions; a locked joint "
            "leaves a 6R arm only for 7"
        )
    joints = _chain_joints(robot)
    locked = [j for j in joints if j.position_start() == joint_index]
    if len(joints) != 7 or not locked:
        raise ModelError("analytic IK: the locked joint is not one of 7 revolute joints in series")
    position = joints.index(locked[0])
    if position not in (0, 6):
        raise ModelError(
            f"analytic IK: with {locked[0].name()} locked the other six are no OPW arm: it "
            f"lies between them (joint {position + 1} of 7), and its value changes their "
            "geometry"
        )
    rest = [j for j in joints if j is not locked[0]]
    return LockedJointIK(robot, locked[0], rest, first=position == 0)
