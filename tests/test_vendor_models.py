"""Robot descriptions as vendors publish them (issue 21): a ROS-Industrial-style package
written by tests/vendor_package.py into a temporary folder -- xacro with $(find) and a
prefix argument, package.xml, binary and ASCII STL collision meshes, DAE and STL visual
meshes, base -> base_link weld, tool0, no acceleration limits -- and the tool given in
the scenario. Poses are re-derived with a Drake plant built here from the bundled
carm_robot (the same kinematics), not with the code under test."""

import json
import logging

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from vendor_package import (
    RESOURCES,
    XRAY_SOURCE_RPY_DEG,
    XRAY_SOURCE_XYZ,
    sweep_scenario,
    vendor_robot,
    write_package,
)

import drakerelax as dr
from drakerelax.limits import one_line
from drakerelax.robot import Robot
from drakerelax.robot.mesh_cache import CACHE_ENV

CARM = "package://drakerelax/robots/carm_robot.urdf"


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv(CACHE_ENV, str(folder))
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    return folder


@pytest.fixture
def package(tmp_path):
    return write_package(tmp_path / "ws")


def carm_plant():
    """The bundled C-arm robot, parsed here by Drake alone: the reference kinematics."""
    from drakerelax.robot import models_dir

    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    parser.package_map().Add("drakerelax", str(models_dir()))
    parser.AddModels(url=CARM)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link"))
    plant.Finalize()
    return plant


def reference_poses(Q, frame="xray_source"):
    plant = carm_plant()
    context = plant.CreateDefaultContext()
    out = []
    for q in Q:
        plant.SetPositions(context, q)
        out.append(plant.GetFrameByName(frame).CalcPoseInWorld(context))
    return out


def test_xacro_package_and_tool_give_the_reference_kinematics(package):
    # robot.packages names kuka_resources only: kuka_kr210_support ($(find) and the
    # package:// meshes) is found by the package.xml above the model.
    robot = vendor_robot(package)
    assert len(robot.collision_meshes) == 7
    assert robot.joint_names == [f"joint_a{k}" for k in range(1, 7)]
    assert np.all(np.isinf(robot.acceleration_limits))  # the vendor file has none
    rng = np.random.default_rng(3)
    Q = rng.uniform(robot.position_lower, robot.position_upper, (20, 6))
    R, p = robot.tool_poses(Q)
    for k, X in enumerate(reference_poses(Q)):
        np.testing.assert_allclose(p[k], X.translation(), atol=1e-12)
        np.testing.assert_allclose(R[k], X.rotation().matrix(), atol=1e-12)
        np.testing.assert_allclose(robot.tool_pose(Q[k]).translation(), X.translation(), atol=1e-12)
    np.testing.assert_allclose(robot.tool_positions(Q), p, atol=1e-12)


def test_base_welded_the_other_way_takes_the_closed_form(package):
    robot = vendor_robot(package)
    assert robot.analytic_ik_reason is None and robot.ik_solver == "analytic"
    robot.ik = "analytic"  # no longer refused
    q = np.array([0.3, -0.2, 0.4, 0.5, 0.6, -0.7])
    X = reference_poses([q])[0]
    solutions = robot.analytic_ik.solve_all(X)
    found = [s for s in solutions if np.all(np.isfinite(s))]
    assert found
    for s in found:  # every branch reaches the pose, by the reference plant's FK
        Y = reference_poses([s])[0]
        np.testing.assert_allclose(Y.translation(), X.translation(), atol=1e-9)
        np.testing.assert_allclose(Y.rotation().matrix(), X.rotation().matrix(), atol=1e-9)
    assert min(np.max(np.abs(s - q)) for s in found) < 1e-9


def test_prefix_argument_and_ros_package_path(package, monkeypatch):
    xacro, resources = package
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(resources.parent))
    robot = Robot(str(xacro), "left_tool0", "left_base", xacro_args={"prefix": "left_"})
    assert robot.joint_names == [f"left_joint_a{k}" for k in range(1, 7)]
    q = np.array([0.1, 0.2, -0.3, 0.4, -0.5, 0.6])
    X = reference_poses([q], "flange")[0]  # carm's flange is tool0's pose
    np.testing.assert_allclose(robot.tool_pose(q).GetAsMatrix4(), X.GetAsMatrix4(), atol=1e-12)


def test_an_unknown_package_is_named_whole(package):
    xacro, _ = package
    with pytest.raises(dr.DrakeRelaxError) as caught:
        Robot(str(xacro), "tool0", "base")
    message = str(caught.value)
    assert "\n" not in message and f"unknown package '{RESOURCES}'" in message
    assert f"robot.packages: {{{RESOURCES}: FOLDER}}" in message


def test_scenario_tool_ik_summary_and_start_notes(package, tmp_path, caplog):
    xacro, resources = package
    text = sweep_scenario(xacro, resources, duration=6.0)  # the paper's 6 s: infeasible
    scenario = dr.scenario_from_yaml(text, base_dir=tmp_path)
    assert scenario.robot.tool_frame.name() == "xray"  # robot.tool_frame defaults to it
    with caplog.at_level(logging.WARNING, logger="drakerelax"):
        result = dr.optimize(scenario, "minimax", max_evaluations=60)
    infeasible = [n for n in result.notes if n.startswith("the nominal path is infeasible")]
    assert len(infeasible) == 1 and "of joint_a4" in infeasible[0]
    assert any("nominal path is infeasible" in r.getMessage() for r in caplog.records)
    # The worst violation named is the worst of the nominal path's, by its own samples.
    initial = result.initial_feasibility.violations
    worst = max(initial, key=lambda v: abs(v.value) / abs(v.limit))
    assert str(worst) in infeasible[0]
    result.save(tmp_path / "out")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["ik"] == "analytic"
    # Every via-point's pose, by the reference plant's FK of the saved q, is its volume's.
    via = json.loads((tmp_path / "out" / "via_points.json").read_text())
    for v, volume in zip(via, scenario.volumes):
        X = reference_poses([v["q"]])[0]
        assert volume.contains(X)


def _two_balls(robot, q):
    """Two pose balls at the tool poses of q and of q moved a little (reachable)."""
    lines = []
    for dq in (0.0, 0.05):
        X = robot.tool_pose(np.asarray(q) + dq)
        rpy = np.degrees(RollPitchYaw(X.rotation()).vector())
        lines.append(
            f"  - pose_ball: {{position: {X.translation().tolist()}, rpy_deg: {rpy.tolist()},"
            " radius: 0.01}"
        )
    return "\n".join(lines)


def test_auto_says_why_it_left_the_closed_form(tmp_path):
    """A 6-joint arm outside both closed forms (the C-arm robot with axis 6 moved 1 cm off
    the wrist centre): Drake IK, and the reason in notes, summary.json and on stderr."""
    from drakerelax.robot import models_dir

    text = (models_dir() / "robots" / "carm_robot.urdf").read_text()
    model = tmp_path / "offset.urdf"
    model.write_text(text.replace('<origin xyz="0.215 0 0"', '<origin xyz="0.215 0.01 0"'))
    q = [0.131, -0.309, 0.247, -1.129, 0.145, 0.95]
    robot = Robot(str(model), "xray_source")
    scenario = dr.scenario_from_yaml(
        f"""
name: offset
robot: {{model: {model}, tool_frame: xray_source, q_seed: {q}}}
path:
{_two_balls(robot, q)}
motion_law: {{minimum_jerk: {{duration: 3.0}}}}
""",
        base_dir=tmp_path,
    )
    assert scenario.robot.ik_solver == "drake"
    result = dr.optimize(scenario, "minimax", max_evaluations=20)
    (note,) = [n for n in result.notes if n.startswith("ik:")]
    assert "axes 4, 5, 6 do not intersect" in note and "not a UR-type" in note
    result.save(tmp_path / "out")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["ik"] == "drake" and note in summary["notes"]


def test_ur5e_on_its_base_frame_takes_the_closed_form(tmp_path, ur5e):
    q = [0.2, -1.3, 1.5, -1.8, -1.5, 0.1]
    scenario = dr.scenario_from_yaml(
        f"""
name: ur
robot: {{model: package://drakerelax/robots/ur5e.urdf, base_frame: base, tool_frame: tool0,
        q_seed: {q}}}
path:
{_two_balls(ur5e, q)}
motion_law: {{minimum_jerk: {{duration: 3.0}}}}
""",
        base_dir=tmp_path,
    )
    result = dr.optimize(scenario, "minimax", max_evaluations=20)
    assert not [n for n in result.notes if n.startswith("ik:")]
    result.save(tmp_path / "out")
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["ik"] == "analytic"
    # base is base_link turned by 180° about z (the UR convention), so with base on the
    # world, base_link is turned by 180°: the via-points by the base_link-welded
    # fixture's FK, turned so, are inside their volumes.
    turn = RigidTransform(RollPitchYaw(0, 0, np.pi), [0, 0, 0])
    for v, volume in zip(result.via_points, scenario.volumes):
        assert volume.contains(turn @ ur5e.tool_pose(v.q))


def test_tool_model_is_welded_with_its_geometry(package, tmp_path):
    tool = tmp_path / "gripper.urdf"
    tool.write_text(
        """<robot name="gripper"><link name="mount">
        <visual><origin xyz="0 0 0.05"/><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
        <collision><origin xyz="0 0 0.05"/><geometry><box size="0.1 0.1 0.1"/></geometry>
        </collision></link></robot>"""
    )
    xacro, resources = package
    text = sweep_scenario(xacro, resources).replace(
        "name: xray}", f"name: tcp_z, model: {tool.name}}}"
    )
    robot = dr.scenario_from_yaml(text, base_dir=tmp_path).robot
    plant = robot.plant
    mount = plant.GetBodyByName("mount")
    q = np.array([0.2, 0.1, -0.2, 0.3, 0.4, 0.5])
    plant.SetPositions(robot.context, q)
    X_W_tool0 = reference_poses([q], "flange")[0]
    np.testing.assert_allclose(
        mount.EvalPoseInWorld(robot.context).GetAsMatrix4(), X_W_tool0.GetAsMatrix4(), atol=1e-12
    )
    inspector = robot.scene_graph.model_inspector()
    assert inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(mount.index()))


def test_kuka_tool_convention_turned_by_rpy(package, tmp_path):
    """KUKA's $TOOL approaches along +x: rpy_deg [0, 90, 0] puts the tool's +z there."""
    xacro, resources = package
    text = sweep_scenario(xacro, resources).replace(
        f"xyz: {XRAY_SOURCE_XYZ}, rpy_deg: {XRAY_SOURCE_RPY_DEG}",
        "xyz: [0.1, 0, 0.2], rpy_deg: [0, 90, 0]",
    )
    robot = dr.scenario_from_yaml(text, base_dir=tmp_path).robot
    q = np.array([0.2, 0.1, -0.2, 0.3, 0.4, 0.5])
    X_W0 = reference_poses([q], "flange")[0]
    X = robot.tool_pose(q)
    np.testing.assert_allclose(X.rotation().col(2), X_W0.rotation().col(0), atol=1e-12)
    np.testing.assert_allclose(X.translation(), X_W0 @ np.array([0.1, 0, 0.2]), atol=1e-12)


def test_cut_messages_keep_names_and_paths():
    path = "/very/long/workspace/" + "x" * 60 + "/src/kuka_kr210_support/urdf/kr210l150.xacro"
    url = "package://kuka_kr210_support/meshes/kr210l150/visual/base_link.dae"
    message = (
        f"robot.model: cannot load '{path}': error: URI '{url}' could not be resolved "
        + "because " * 30
        + "the end"
    )
    cut = one_line(message, 300)
    assert len(cut) <= 300 and cut.startswith("robot.model:")
    assert f"'{path}'" in cut and f"'{url}'" in cut and cut.endswith("the end")
    tiny = one_line(message, 60)
    assert len(tiny) <= 60 and tiny.startswith("robot.model:")
    assert len(one_line("x" * 1000, 100)) == 100


def test_a_xacro_error_is_one_line(package, tmp_path):
    broken = tmp_path / "broken.xacro"
    broken.write_text(
        '<robot name="b" xmlns:xacro="http://wiki.ros.org/xacro"><link name="$(arg nope)"/></robot>'
    )
    with pytest.raises(dr.DrakeRelaxError) as caught:
        Robot(str(broken), "x")
    message = str(caught.value)
    assert "\n" not in message and "broken.xacro: xacro:" in message and "nope" in message


def test_the_json_schema_takes_the_vendor_scenario(package):
    """The JSON Schema (drakerelax schema) accepts the new keys as the loader
    does, and refuses a robot with neither tool_frame nor tool, as the loader does."""
    import jsonschema

    from drakerelax.scenario.json_schema import read_document, scenario_json_schema

    schema = scenario_json_schema()  # tests/test_docs.py: the bundled file is this
    xacro, resources = package
    text = sweep_scenario(xacro, resources, extra="  xacro_args: {prefix: '', flag: true}")
    document = read_document(text)
    jsonschema.validate(document, schema)
    del document["robot"]["tool"]
    assert not jsonschema.Draft202012Validator(schema).is_valid(document)
    with pytest.raises(dr.ScenarioError, match="robot.tool_frame: missing"):
        dr.scenario_from_yaml(text.replace(text[text.index("  tool: {") :].split("\n")[0], ""))
