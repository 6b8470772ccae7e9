"""Robot: batched FK against the plant's own FK, joints and limits against the URDF,
and the errors for bad models, frames and limit vectors."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

import drakerelax as dr
from drakerelax.robot import models_dir

ROBOTS = models_dir() / "robots"


def urdf_movable_joints(path):
    """(name, lower, upper, velocity) of every non-fixed joint, read from the XML."""
    joints = []
    for joint in ET.parse(path).getroot().iter("joint"):
        if joint.get("type") in ("revolute", "prismatic"):
            limit = joint.find("limit")
            joints.append(
                (
                    joint.get("name"),
                    float(limit.get("lower")),
                    float(limit.get("upper")),
                    float(limit.get("velocity")),
                )
            )
    return joints


def random_configurations(robot, n, rng):
    lo = np.maximum(robot.position_lower, -2 * np.pi)
    hi = np.minimum(robot.position_upper, 2 * np.pi)
    return rng.uniform(lo, hi, size=(n, robot.num_positions))


@pytest.mark.parametrize("which", ["carm", "ur5e"])
def test_batched_tool_poses_equal_plant_fk(which, request):
    robot = request.getfixturevalue(which)
    rng = np.random.default_rng(0)
    Q = random_configurations(robot, 50, rng)
    R, p = robot.tool_poses(Q)
    assert R.shape == (50, 3, 3) and p.shape == (50, 3)
    plant, context = robot.plant, robot.plant.CreateDefaultContext()
    for k, q in enumerate(Q):
        plant.SetPositions(context, q)
        X = plant.CalcRelativeTransform(context, plant.world_frame(), robot.tool_frame)
        np.testing.assert_allclose(R[k], X.rotation().matrix(), rtol=0, atol=1e-12)
        np.testing.assert_allclose(p[k], X.translation(), rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.tool_positions(Q), p, rtol=0, atol=1e-12)  # position-only FK


@pytest.mark.parametrize("which, urdf", [("carm", "carm_robot.urdf"), ("ur5e", "ur5e.urdf")])
def test_joint_names_and_limits_match_urdf(which, urdf, request):
    robot = request.getfixturevalue(which)
    joints = urdf_movable_joints(ROBOTS / urdf)
    assert len(joints) == robot.num_positions == 6
    assert sorted(robot.joint_names) == sorted(name for name, *_ in joints)
    for name, lower, upper, velocity in joints:
        joint = robot.plant.GetJointByName(name)
        i = joint.position_start()
        assert robot.joint_names[i] == name
        assert robot.position_lower[i] == pytest.approx(lower, abs=1e-12)
        assert robot.position_upper[i] == pytest.approx(upper, abs=1e-12)
        assert robot.velocity_limits[i] == pytest.approx(velocity, abs=1e-12)
        assert joint.position_lower_limits()[0] == pytest.approx(lower, abs=1e-12)


def test_carm_acceleration_limits_as_given(carm):
    np.testing.assert_array_equal(carm.acceleration_limits, [2.5, 2.5, 2.5, 7, 7, 10])


def test_unknown_tool_frame_lists_existing_frames():
    with pytest.raises(dr.ModelError, match="unknown frame") as info:
        dr.Robot("package://drakerelax/robots/carm_robot.urdf", "xray_sourse")
    message = str(info.value)
    assert "xray_sourse" in message
    assert "xray_source" in message.split(";", 1)[1]  # among the listed frames
    assert "link_6" in message


def test_missing_model_file(tmp_path):
    with pytest.raises(dr.ModelError, match="not found"):
        dr.Robot(tmp_path / "no_such_robot.urdf", "tool0")


@pytest.mark.parametrize("limits", [[1.0] * 5, [1.0] * 7])
def test_wrong_length_acceleration_limits(limits):
    with pytest.raises(dr.ModelError, match="expected 6 values"):
        dr.Robot("package://drakerelax/robots/ur5e.urdf", "tool0", acceleration_limits=limits)
