"""The closed form of UR-type arms (drakerelax/robot/ur_ik.py), re-derived by the Drake
plant's own forward kinematics: every branch reaches the pose, the configuration the pose
came from is among the branches, and the nearest branch is the nearest."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

import drakerelax as dr
from drakerelax.robot.tool import Tool
from drakerelax.robot.ur_ik import OffsetWristIK

UR5E = "package://drakerelax/robots/ur5e.urdf"


def wrapped(a):
    return np.angle(np.exp(1j * np.asarray(a)))


def check(robot, count, seed):
    ik = robot.analytic_ik
    assert isinstance(ik, OffsetWristIK)
    rng = np.random.default_rng(seed)
    reached = 0
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, 6)
        X = robot.tool_pose(q)
        branches = ik.solve_all(X, q)
        found = branches[~np.isnan(branches).any(axis=1)]
        for s in found:  # each branch, by the plant's FK
            np.testing.assert_allclose(
                robot.tool_pose(s).GetAsMatrix4(), X.GetAsMatrix4(), atol=1e-9
            )
        reached += np.min(np.abs(wrapped(found - q)).max(axis=1)) < 1e-8
    assert reached == count


@pytest.mark.parametrize("base", ["base_link", "base"])
def test_every_branch_reaches_the_pose(base):
    check(dr.Robot(UR5E, "tool0", base), 200, 1)


def test_tilted_base_and_a_scenario_tool():
    tool = Tool("tool0", RigidTransform(RollPitchYaw(0.3, -0.2, 1.0), [0.02, -0.01, 0.15]))
    X_WB = RigidTransform(RollPitchYaw(0.4, 0.1, -0.7), [0.5, -0.3, 1.2])
    check(dr.Robot(UR5E, None, "base", X_WB=X_WB, tool=tool), 100, 2)


def test_nearest_is_the_nearest_branch_within_the_limits(ur5e):
    ik, rng = ur5e.analytic_ik, np.random.default_rng(3)
    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, 6)
        warm = q + rng.normal(0, 0.05, 6)
        X = ur5e.tool_pose(q)
        got = ik.nearest(X, warm)
        np.testing.assert_allclose(ur5e.tool_pose(got).GetAsMatrix4(), X.GetAsMatrix4(), atol=1e-9)
        assert np.all(got >= ik.lower) and np.all(got <= ik.upper)
        # Against every branch shifted by whole turns towards the warm start.
        branches = ik.solve_all(ur5e.tool_pose(q))
        branches = branches[~np.isnan(branches).any(axis=1)]
        shifted = branches + np.round((warm - branches) / (2 * np.pi)) * 2 * np.pi
        cost = (((shifted - warm) * ik.weights) ** 2).sum(axis=1)
        assert (((got - warm) * ik.weights) ** 2).sum() <= cost.min() + 1e-12


def test_wrist_singularity_takes_the_free_angle_from_the_warm_start(ur5e):
    """With q5 = 0 axis 6 is parallel to axis 2: only q2 + q3 + q4 + q6 is fixed (up to
    the axes' senses); the warm start's split is kept and the pose reached exactly."""
    q = np.array([0.3, -1.2, 1.4, -1.8, 0.0, 0.2])
    X = ur5e.tool_pose(q)
    warm = q + np.array([0, 0, 0, 0.1, 0, 0])
    got = ur5e.analytic_ik.nearest(X, warm)
    np.testing.assert_allclose(ur5e.tool_pose(got).GetAsMatrix4(), X.GetAsMatrix4(), atol=1e-9)


def test_out_of_reach_has_no_branch(ur5e):
    X = RigidTransform([3.0, 0.0, 0.5])
    assert np.isnan(ur5e.analytic_ik.solve_all(X)).all()
    assert ur5e.analytic_ik.nearest(X, np.zeros(6)) is None
