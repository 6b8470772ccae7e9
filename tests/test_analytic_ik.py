"""The closed-form OPW inverse kinematics, re-derived: Drake's FK on every branch, the
paper's own forward kinematics, Drake's InverseKinematics on the case-A targets, the
class test, the 2π / joint-limit handling, and the solver choice (``robot.ik``)."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

import drakerelax as dr
from drakerelax.robot import OrthoParallelIK, models_dir

CARM = "package://drakerelax/robots/carm_robot.urdf"
UR5E = "package://drakerelax/robots/ur5e.urdf"
TOL = 1e-10  # m / rad: the closed form is exact up to rounding


def pose_error(X, Y):
    """max(|Δp|, rotation angle) between two RigidTransforms."""
    angle = X.rotation().inverse().multiply(Y.rotation()).ToAngleAxis().angle()
    return max(np.abs(X.translation() - Y.translation()).max(), angle)


def wrap(a):
    return np.mod(a + np.pi, 2 * np.pi) - np.pi


def random_q(robot, n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.position_lower, robot.position_upper, (n, robot.num_positions))


@pytest.fixture(scope="module")
def carm():
    robot = dr.Robot(CARM, "xray_source")
    return robot, robot.analytic_ik


def variant(tmp_path, replacements, tool="xray_source", X_WB=None, ik="auto"):
    """The C-arm URDF with text replacements (other signs, offsets, limits, frames)."""
    text = (models_dir() / "robots" / "carm_robot.urdf").read_text()
    for old, new in replacements:
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / "variant.urdf"
    path.write_text(text)
    return dr.Robot(path, tool, X_WB=X_WB, ik=ik)


def check_all_branches(robot, ik, Q_in, singular_tol=1e-6):
    """Drake's FK of every branch is the target, and the original q is among them."""
    targets = [robot.tool_pose(q) for q in Q_in]
    R = np.array([X.rotation().matrix() for X in targets])
    p = np.array([X.translation() for X in targets])
    worst, checked = 0.0, 0
    for q, X, Q in zip(Q_in, targets, ik.solve_all_batch(R, p)):
        ok = Q[~np.isnan(Q).any(axis=1)]
        assert len(ok) >= 2  # the original branch, and its wrist flip
        for q_b in ok:
            worst = max(worst, pose_error(robot.tool_pose(q_b), X))
        theta = q[ik.index] * ik.sign + ik.offset
        if abs(math.sin(theta[4])) > singular_tol and abs(math.sin(theta[2] + ik._psi3)) > 1e-6:
            assert np.abs(wrap(ok - q)).max(axis=1).min() < 1e-8, q
            checked += 1
    assert worst <= TOL, worst
    return checked


def opw_forward(ik, q):
    """The paper's forward kinematics (Brandstötter et al. 2014, eqs. 1-3) from the
    extracted parameters, between the extracted base and tool transforms."""
    t = q[ik.index] * ik.sign + ik.offset
    k, psi3 = math.hypot(ik.a2, ik.c3), math.atan2(ik.a2, ik.c3)
    cx1 = ik.c2 * math.sin(t[1]) + k * math.sin(t[1] + t[2] + psi3) + ik.a1
    cz1 = ik.c2 * math.cos(t[1]) + k * math.cos(t[1] + t[2] + psi3)
    c = np.array(
        [
            cx1 * math.cos(t[0]) - ik.b * math.sin(t[0]),
            cx1 * math.sin(t[0]) + ik.b * math.cos(t[0]),
            cz1 + ik.c1,
        ]
    )
    Rz, Ry = RotationMatrix.MakeZRotation, RotationMatrix.MakeYRotation
    R = Rz(t[0]) @ Ry(t[1] + t[2]) @ Rz(t[3]) @ Ry(t[4]) @ Rz(t[5])
    return ik.X_WO @ RigidTransform(R, c + ik.c4 * R.matrix()[:, 2]) @ ik.X_EG


# Other signs and offsets: axes 2 and 4 flipped, links 3 and 5 turned at q = 0, a
# shoulder offset b, a tilted, shifted base and another tool frame.
VARIANT = [
    ('<axis xyz="0 1.0 0"/>\n    <!-- -50', '<axis xyz="0 -1.0 0"/>\n    <!-- -50'),
    ('<origin xyz="0 0 1.15" rpy="0 0 0"/>', '<origin xyz="0 0.05 1.15" rpy="0 0.4 0"/>'),
    ('<origin xyz="0.7 0 0" rpy="0 0 0"/>', '<origin xyz="0.7 0 0" rpy="0.7 0 0"/>'),
    (
        '<axis xyz="1.0 0 0"/>\n    <!-- -350 .. +350 deg, 136',
        '<axis xyz="-1.0 0 0"/>\n    <!-- -350 .. +350 deg, 136',
    ),
]
X_WB_TILTED = RigidTransform(RollPitchYaw(0.3, -0.2, 1.0), [0.5, -1.0, 0.2])


def test_parameters_from_geometry(carm):
    robot, ik = carm
    expected = dict(a1=0.35, a2=-0.041, b=0.0, c1=0.675, c2=1.15, c3=1.2, c4=0.215)
    for name, value in expected.items():
        assert getattr(ik, name) == pytest.approx(value, abs=1e-12), name
    np.testing.assert_array_equal(ik.sign, np.ones(6))
    np.testing.assert_allclose(ik.offset, [0, 0, np.pi / 2, 0, 0, 0], atol=1e-12)
    context = robot.plant.CreateDefaultContext()
    X_FG = robot.plant.GetFrameByName("flange").CalcPose(context, robot.tool_frame)
    assert pose_error(ik.X_EG, X_FG.inverse()) < 1e-12  # E is the model's flange here
    assert robot.analytic_ik is ik  # built once per robot


def test_paper_forward_kinematics_matches_drake(carm, tmp_path):
    other = variant(tmp_path, VARIANT, tool="detector", X_WB=X_WB_TILTED)
    for robot in (carm[0], other):
        for q in random_q(robot, 200, 1):
            assert pose_error(opw_forward(robot.analytic_ik, q), robot.tool_pose(q)) < 1e-12


def test_every_branch_of_5000_random_configurations(carm):
    robot, ik = carm
    assert check_all_branches(robot, ik, random_q(robot, 5000, 0)) > 4900


def test_variant_signs_offsets_base_and_tool(tmp_path):
    robot = variant(tmp_path, VARIANT, tool="detector", X_WB=X_WB_TILTED)
    ik = robot.analytic_ik
    assert ik.b == pytest.approx(0.05, abs=1e-12)
    assert ik.sign[1] == -1 and ik.sign[3] == -1 and abs(ik.offset[3]) > 0.1
    assert check_all_branches(robot, ik, random_q(robot, 5000, 2)) > 4900


def test_nearest_is_the_nearest_branch_within_the_limits(carm):
    """nearest (scalar) against solve_all (vectorised), each joint shifted by 2π."""
    robot, ik = carm
    rng = np.random.default_rng(3)
    lo, hi = robot.position_lower, robot.position_upper
    for q in random_q(robot, 1000, 4):
        q_warm = np.clip(q + rng.normal(0, 0.5, 6), lo, hi)
        X = robot.tool_pose(q)
        Q = ik.solve_all(X, q_hint=q_warm)
        Q = q_warm + wrap(Q - q_warm)
        Q = np.where(Q > hi + 1e-12, Q - 2 * np.pi, Q)
        Q = np.where(Q < lo - 1e-12, Q + 2 * np.pi, Q)
        cost = np.sum(((Q - q_warm) * ik.weights) ** 2, axis=1)
        cost[~np.all((Q >= lo - 1e-12) & (Q <= hi + 1e-12), axis=1) | np.isnan(cost)] = np.inf
        got = ik.nearest(X, q_warm)
        np.testing.assert_allclose(got, Q[np.argmin(cost)], atol=1e-12)
        assert pose_error(robot.tool_pose(got), X) < TOL
        assert robot.within_position_limits(got)


def test_two_pi_turns_follow_the_warm_start(carm):
    robot, ik = carm
    q = np.array([0.3, 0.2, -0.4, 4.0, 0.6, -5.0])  # joints 4 and 6 beyond ±π (±350°)
    X = robot.tool_pose(q)
    np.testing.assert_allclose(ik.nearest(X, q), q, atol=1e-9)
    turned = q + np.array([0, 0, 0, -2 * np.pi, 0, 2 * np.pi])
    np.testing.assert_allclose(ik.nearest(X, turned), turned, atol=1e-9)
    # Joint 4 at 4.0 - 2π from a warm start at 6.0: the turn that is nearest is 4.0.
    warm = q + np.array([0, 0, 0, 2.0, 0, 0])
    assert ik.nearest(X, warm)[3] == pytest.approx(4.0, abs=1e-9)
    # A warm start beyond the limit is clipped first; the result stays within the limits.
    q_ik = dr.solve_via_point(robot, dr.FixedPose(X.translation(), _rpy_deg(X)), [], q + 9, 0)
    assert robot.within_position_limits(q_ik) and pose_error(robot.tool_pose(q_ik), X) < 1e-9


def _rpy_deg(X):
    return np.degrees(RollPitchYaw(X.rotation()).vector())


def test_no_branch_within_the_limits_is_an_ik_error(carm, tmp_path):
    robot, _ = carm
    narrow = variant(  # joint 2 limited to ±0.1 rad
        tmp_path, [('lower="-0.872665" upper="1.483530"', 'lower="-0.1" upper="0.1"')]
    )
    X = robot.tool_pose(np.array([0.3, 0.6, -0.4, 0.5, 0.6, 0.2]))
    assert narrow.analytic_ik.nearest(X, np.zeros(6)) is None
    volume = dr.FixedPose(X.translation(), _rpy_deg(X))
    with pytest.raises(dr.IKError, match="via-point 4: .*every IK branch.*outside its limits"):
        dr.solve_via_point(narrow, volume, [], np.zeros(6), 4)
    far = dr.FixedPose([5.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(dr.IKError, match="via-point 2: .*out of the arm's reach") as info:
        dr.solve_via_point(robot, far, [], np.zeros(6), 2)
    assert "\n" not in str(info.value)


def test_wrist_singularity_takes_q4_from_warm_start(carm):
    robot, ik = carm
    q = np.array([0.3, 0.2, -0.4, 0.0, 0.0, 0.5])  # q5 = 0: only q4 + q6 matters
    X = robot.tool_pose(q)
    got = ik.nearest(X, np.array([0.3, 0.2, -0.4, 0.8, 0.0, 0.5]))
    assert got[3] == pytest.approx(0.8, abs=1e-12)
    assert got[3] + got[5] == pytest.approx(0.5, abs=1e-9)
    assert pose_error(robot.tool_pose(got), X) < TOL


def test_shoulder_singularity_takes_q1_from_hint(carm):
    robot, ik = carm
    R = RotationMatrix(RollPitchYaw(0.2, 0.5, -0.3))
    X = RigidTransform(R, np.array([0.0, 0.0, 2.2]) - R.multiply(ik._c_G))  # centre on axis 1
    ok = (Q := ik.solve_all(X, q_hint=np.full(6, 0.7)))[~np.isnan(Q).any(axis=1)]
    assert len(ok) >= 4
    d = np.abs(wrap(ok[:, 0] - 0.7))
    assert np.all(np.isclose(d, 0) | np.isclose(d, np.pi))
    for q_b in ok:
        assert pose_error(robot.tool_pose(q_b), X) < TOL


def test_matches_drake_ik_on_the_case_a_chain(case_a):
    """Drake's InverseKinematics and the closed form along case A's nominal arc, each
    chained from q_seed as the evaluator does."""
    robot = case_a.robot
    assert robot.ik == "auto" and robot.analytic_ik is not None
    drake = dr.Robot(CARM, "xray_source", ik="drake")
    q_drake = q_ana = case_a.q_seed
    for index, volume in enumerate(case_a.volumes):
        u = volume.nominal_parameters
        q_drake = dr.solve_via_point(drake, volume, u, q_drake, index)
        q_ana = dr.solve_via_point(robot, volume, u, q_ana, index)
        assert pose_error(robot.tool_pose(q_ana), volume.pose(u)) < TOL
        # Drake pins the pose to ~1e-6; near the wrist singularity (|q5| = 0.076 rad at
        # via-point 1) that is ~1e-5 rad in the joints.
        np.testing.assert_allclose(q_ana, q_drake, atol=2e-5, err_msg=f"via-point {index}")


@pytest.mark.parametrize(
    "model, tool, replacements, why",
    [
        (CARM, "link_3", None, "3 revolute joints"),
        (
            CARM,
            "xray_source",
            [('<axis xyz="0 1.0 0"/>\n    <!-- -210', '<axis xyz="0 1.0 0.01"/>\n    <!-- -210')],
            "axes 2 and 3 are not parallel",
        ),
        (
            CARM,
            "xray_source",
            [('<origin xyz="0.215 0 0"', '<origin xyz="0.215 0.01 0"')],
            "axes 4, 5, 6 do not intersect",
        ),
    ],
)
def test_outside_the_class(tmp_path, model, tool, replacements, why):
    if replacements is None:
        robot = dr.Robot(model, tool)
    else:
        robot = variant(tmp_path, replacements, tool=tool)
    assert robot.analytic_ik is None and "\n" not in robot.analytic_ik_reason
    with pytest.raises(dr.ModelError, match=why) as error:
        OrthoParallelIK.from_robot(robot)
    assert "\n" not in str(error.value)
    with pytest.raises(dr.ModelError, match=f"robot.ik: analytic IK: .*{why}"):
        robot.ik = "analytic"


def test_neither_closed_form_says_both_reasons(tmp_path):
    robot = variant(tmp_path, [('<origin xyz="0.215 0 0"', '<origin xyz="0.215 0.01 0"')])
    why = robot.analytic_ik_reason
    assert "axes 4, 5, 6 do not intersect" in why and "not a UR-type" in why


def test_ur5e_takes_the_offset_wrist_closed_form(ur5e):
    """The UR5e (offset wrist) is solved in closed form; ``ik: drake`` still takes Drake."""
    assert ur5e.ik_solver == "analytic" and ur5e.analytic_ik_reason is None
    q = np.array([0.3, -1.2, 1.4, -1.8, -1.5, 0.2])
    X = ur5e.tool_pose(q)
    volume = dr.FixedPose(X.translation(), _rpy_deg(X))
    q_ik = dr.solve_via_point(ur5e, volume, [], q + 0.05, 0)  # the closed form, by "auto"
    np.testing.assert_allclose(q_ik, q, atol=1e-9)
    drake = dr.Robot(UR5E, "tool0", ik="drake")
    assert drake.ik_solver == "drake"
    q_drake = dr.solve_via_point(drake, volume, [], q + 0.05, 0)
    assert pose_error(drake.tool_pose(q_drake), X) < 1e-5


SCENARIO = """
name: ik_key
robot: {{model: {model}, tool_frame: {tool}, q_seed: [0, 0, 0, 0, 0, 0]{ik}}}
path:
  - fixed_pose: {{position: [0.4, 0.1, 0.5], rpy_deg: [180, 0, 0]}}
  - fixed_pose: {{position: [0.4, 0.2, 0.5], rpy_deg: [180, 0, 0]}}
motion_law: {{minimum_jerk: {{duration: 2.0}}}}
"""


@pytest.mark.parametrize(
    "model, tool, ik, expected",
    [
        (CARM, "xray_source", "", "auto"),
        (CARM, "xray_source", ", ik: drake", "drake"),
        (CARM, "xray_source", ", ik: analytic", "analytic"),
        (UR5E, "tool0", ", ik: drake", "drake"),
        (
            CARM,
            "xray_source",
            ", ik: x",
            r"robot.ik: unknown solver 'x' \(known: auto, analytic, drake\)",
        ),
        (UR5E, "tool0", ", ik: analytic", "analytic"),
    ],
)
def test_scenario_key(tmp_path, model, tool, ik, expected):
    path = tmp_path / "s.yaml"
    path.write_text(SCENARIO.format(model=model, tool=tool, ik=ik))
    if expected in ("auto", "drake", "analytic"):
        assert dr.load_scenario(path).robot.ik == expected
    else:
        with pytest.raises(dr.ScenarioError, match=expected) as error:
            dr.load_scenario(path)
        assert "\n" not in str(error.value)
