"""Re-derive the documented figures of models/robots/*.urdf with Drake FK.

Independent of any drakerelax code: the URDFs are loaded directly with pydrake.
"""

import math
import warnings

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from drakerelax.robot import models_dir

ROBOTS = models_dir() / "robots"
CARM = ROBOTS / "carm_robot.urdf"
UR5E = ROBOTS / "ur5e.urdf"


def load(path):
    plant = MultibodyPlant(0.0)
    (model,) = Parser(plant).AddModels(str(path))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link", model))
    plant.Finalize()
    return plant, plant.CreateDefaultContext()


def pose(plant, context, name, relative_to=None):
    base = plant.world_frame() if relative_to is None else plant.GetFrameByName(relative_to)
    return plant.CalcRelativeTransform(context, base, plant.GetFrameByName(name))


def random_qs(plant, n=5, seed=0):
    rng = np.random.default_rng(seed)
    lo = plant.GetPositionLowerLimits()
    hi = plant.GetPositionUpperLimits()
    return [rng.uniform(lo, hi) for _ in range(n)]


# --------------------------------------------------------------------------- carm

A1, A2, C1, C2, C3, C4 = 0.35, -0.041, 0.675, 1.15, 1.2, 0.215

CARM_LIMITS = {  # name: (lower deg, upper deg, velocity deg/s)
    "joint_a1": (-185, 185, 105),
    "joint_a2": (-50, 85, 101),
    "joint_a3": (-210, 78, 107),
    "joint_a4": (-350, 350, 136),
    "joint_a5": (-125, 125, 129),
    "joint_a6": (-350, 350, 206),
}


@pytest.fixture(scope="module")
def carm():
    return load(CARM)


def test_carm_name_and_dofs(carm):
    plant, _ = carm
    assert plant.num_positions() == 6
    assert plant.GetModelInstanceName(plant.GetModelInstanceByName("carm_robot")) == "carm_robot"
    for name in ["flange", "carm", "isocenter", "xray_source", "detector"]:
        assert plant.HasBodyNamed(name)


def test_carm_zero_pose(carm):
    plant, context = carm
    plant.SetPositions(context, np.zeros(6))
    wrist = pose(plant, context, "link_5").translation()
    np.testing.assert_allclose(wrist, [A1 + C3, 0, C1 + C2 + abs(A2)], atol=1e-12)
    np.testing.assert_allclose(wrist, [1.55, 0, 1.866], atol=1e-12)
    X_WF = pose(plant, context, "flange")
    np.testing.assert_allclose(X_WF.translation(), [1.765, 0, 1.866], atol=1e-12)
    np.testing.assert_allclose(X_WF.rotation().col(2), [1, 0, 0], atol=1e-12)
    # all joint frames aligned with the base at zero
    for i in range(1, 7):
        R = pose(plant, context, f"link_{i}").rotation().matrix()
        np.testing.assert_allclose(R, np.eye(3), atol=1e-12)


def test_carm_imaging_frames(carm):
    plant, context = carm
    for q in random_qs(plant):
        plant.SetPositions(context, q)
        X_FI = pose(plant, context, "isocenter", "flange")
        np.testing.assert_allclose(X_FI.translation(), [0.9, 0, 0.3], atol=1e-12)
        X_WF = pose(plant, context, "flange")
        X_WI = pose(plant, context, "isocenter")
        X_WS = pose(plant, context, "xray_source")
        X_WD = pose(plant, context, "detector")
        p_I, p_S, p_D = X_WI.translation(), X_WS.translation(), X_WD.translation()
        assert np.linalg.norm(p_I - p_S) == pytest.approx(0.75, abs=1e-12)
        assert np.linalg.norm(p_D - p_I) == pytest.approx(0.45, abs=1e-12)
        assert np.linalg.norm(p_D - p_S) == pytest.approx(1.2, abs=1e-12)
        z_S = X_WS.rotation().col(2)
        np.testing.assert_allclose(z_S, (p_I - p_S) / 0.75, atol=1e-12)
        np.testing.assert_allclose(z_S, (p_D - p_I) / 0.45, atol=1e-12)
        np.testing.assert_allclose(X_WS.rotation().col(0), X_WF.rotation().col(2), atol=1e-12)
        for X in (X_WI, X_WD):
            np.testing.assert_allclose(X.rotation().matrix(), X_WS.rotation().matrix(), atol=1e-12)
    # orientation of the imaging frames in F, as documented
    R_F = np.array([[0, 1, 0], [0, 0, 1], [1, 0, 0]], float)
    for name in ["isocenter", "xray_source", "detector"]:
        R = pose(plant, context, name, "flange").rotation().matrix()
        np.testing.assert_allclose(R, R_F, atol=1e-15)


def test_carm_spherical_wrist(carm):
    plant, context = carm
    for q in random_qs(plant):
        plant.SetPositions(context, q)
        lines = []
        for name in ["joint_a4", "joint_a5", "joint_a6"]:
            joint = plant.GetJointByName(name)
            X_WJ = joint.frame_on_child().CalcPoseInWorld(context)
            axis = X_WJ.rotation() @ joint.revolute_axis()
            lines.append((X_WJ.translation(), axis))
        wrist = pose(plant, context, "link_5").translation()
        for p, u in lines:
            # distance from the wrist centre to each axis line
            d = np.linalg.norm(np.cross(wrist - p, u))
            assert d < 1e-12
        # and the three axes are not all parallel (5 is perpendicular to 4 and 6)
        assert abs(np.dot(lines[0][1], lines[1][1])) < 1e-12
        assert abs(np.dot(lines[1][1], lines[2][1])) < 1e-12


def test_carm_limits(carm):
    plant, _ = carm
    for name, (lo, hi, vel) in CARM_LIMITS.items():
        j = plant.GetJointByName(name)
        assert j.type_name() == "revolute"
        assert j.position_lower_limits()[0] == pytest.approx(math.radians(lo), abs=1e-6)
        assert j.position_upper_limits()[0] == pytest.approx(math.radians(hi), abs=1e-6)
        assert j.velocity_upper_limits()[0] == pytest.approx(math.radians(vel), abs=1e-6)
        assert j.velocity_lower_limits()[0] == pytest.approx(-math.radians(vel), abs=1e-6)
        assert np.isinf(j.acceleration_upper_limits()[0])  # none in the file


def test_carm_masses(carm):
    plant, context = carm
    masses = [plant.GetBodyByName(f"link_{i}").default_mass() for i in range(1, 7)]
    assert masses[0] == pytest.approx(400) and masses[-1] == pytest.approx(10)
    assert plant.GetBodyByName("carm").default_mass() == pytest.approx(300)


# --------------------------------------------------------------------------- ur5e

UR5E_DH = dict(
    d=[0.1625, 0, 0, 0.1333, 0.0997, 0.0996],
    a=[0, -0.425, -0.3922, 0, 0, 0],
    alpha=[math.pi / 2, 0, 0, math.pi / 2, -math.pi / 2, 0],
)
UR5E_JOINTS = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
]


def dh(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, d],
            [0, 0, 0, 1],
        ]
    )


def ur5e_fk_dh(q):
    T = np.eye(4)
    for i in range(6):
        T = T @ dh(q[i], UR5E_DH["d"][i], UR5E_DH["a"][i], UR5E_DH["alpha"][i])
    return T


@pytest.fixture(scope="module")
def ur5e():
    return load(UR5E)


def test_ur5e_joints_and_limits(ur5e):
    plant, _ = ur5e
    assert plant.num_positions() == 6
    assert plant.HasModelInstanceNamed("ur5e")
    for name in [
        "base_link",
        "shoulder_link",
        "upper_arm_link",
        "forearm_link",
        "wrist_1_link",
        "wrist_2_link",
        "wrist_3_link",
        "tool0",
    ]:
        assert plant.HasFrameNamed(name)
    for name in UR5E_JOINTS:
        j = plant.GetJointByName(name)
        lim = math.pi if name == "elbow_joint" else 2 * math.pi
        assert j.position_lower_limits()[0] == pytest.approx(-lim)
        assert j.position_upper_limits()[0] == pytest.approx(lim)
        assert j.velocity_upper_limits()[0] == pytest.approx(math.pi)
    total = sum(
        plant.GetBodyByName(b).default_mass()
        for b in [
            "base_link_inertia",
            "shoulder_link",
            "upper_arm_link",
            "forearm_link",
            "wrist_1_link",
            "wrist_2_link",
            "wrist_3_link",
        ]
    )
    assert 18 < total < 24


def test_ur5e_dh_fk(ur5e):
    plant, context = ur5e
    # ur_description: DH base frame "base" = base_link rotated by pi about z.
    X_BLB = RigidTransform(RotationMatrix.MakeZRotation(math.pi))
    np.testing.assert_allclose(
        pose(plant, context, "base", "base_link").GetAsMatrix4(), X_BLB.GetAsMatrix4(), atol=1e-12
    )
    qs = [np.zeros(6)] + random_qs(plant, n=5)
    for q in qs:
        plant.SetPositions(context, q)
        T_expected = X_BLB.GetAsMatrix4() @ ur5e_fk_dh(q)
        T = pose(plant, context, "tool0").GetAsMatrix4()
        np.testing.assert_allclose(T, T_expected, atol=1e-9)
    plant.SetPositions(context, np.zeros(6))
    p = pose(plant, context, "tool0").translation()
    # q = 0: arm stretched out horizontally, tool0 at (0.8172, 0.2329, 0.0628) in base_link
    np.testing.assert_allclose(p, [0.425 + 0.3922, 0.1333 + 0.0996, 0.1625 - 0.0997], atol=1e-12)


# --------------------------------------------------------------------------- parser


@pytest.mark.parametrize("path", [CARM, UR5E])
def test_parses_without_warnings(path, capfd):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load(path)
    out, err = capfd.readouterr()
    assert "warning" not in (out + err).lower(), out + err


def test_package_xml():
    from pydrake.multibody.parsing import PackageMap

    pm = PackageMap()
    pm.AddPackageXml(str(models_dir() / "package.xml"))
    assert pm.Contains("drakerelax")
