"""Vendor meshes (issue 21): STL and COLLADA converted to the OBJ Drake reads, once, by
content, into the cache folder; COLLADA units applied; visual meshes drawn; a mesh that
cannot be found named whole; the note that collision meshes are convex hulls. The
fixtures are tests/vendor_package.py's; the converted files are checked against the
source meshes read here with numpy alone."""

import hashlib
import logging
import re

import numpy as np
import pytest
from vendor_package import (
    ascii_stl_vertices,
    binary_stl_vertices,
    obj_vertices,
    sweep_scenario,
    vendor_robot,
    write_dae_z_up,
    write_package,
)

import drakerelax as dr
from drakerelax.robot import Robot
from drakerelax.robot.mesh_cache import CACHE_ENV


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv(CACHE_ENV, str(folder))
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    return folder


@pytest.fixture
def package(tmp_path):
    return write_package(tmp_path / "ws")


def test_collision_stl_converted_once_by_content(package, cache):
    xacro, _ = package
    vendor_robot(package)
    converted = sorted((cache / "meshes").glob("*.obj"))
    # 7 collision STLs and 3 visual STLs of 7 distinct boxes: one OBJ per distinct content
    support = xacro.parent.parent
    stls = sorted(support.glob("meshes/kr210l150/*/*.stl"))
    contents = {p.read_bytes() for p in stls}
    assert len(converted) == len(contents)
    stamps = {p: p.stat().st_mtime_ns for p in converted}
    vendor_robot(package)  # the second load converts nothing
    assert {p: p.stat().st_mtime_ns for p in converted} == stamps
    # Each OBJ has the vertices of its STL, read here with numpy alone.
    collision = support / "meshes" / "kr210l150" / "collision"
    for k, name in enumerate(["base_link", "link_1"]):
        stl = collision / f"{name}.stl"
        vertices = (ascii_stl_vertices if k % 2 == 0 else binary_stl_vertices)(stl)

        digest = hashlib.sha256(stl.read_bytes()).hexdigest()[:32]
        (obj,) = (cache / "meshes").glob(f"{digest}-*.obj")
        expected = np.unique(np.round(vertices, 6), axis=0)
        got = np.unique(np.round(obj_vertices(obj), 6), axis=0)
        np.testing.assert_allclose(got, expected, atol=1e-6)


def test_dae_collision_mesh_honours_its_units(tmp_path):
    """A COLLADA collision mesh in millimetres (Z up): the OBJ is in metres."""
    import trimesh

    box = trimesh.creation.box((100.0, 200.0, 300.0))  # mm
    dae = tmp_path / "box.dae"
    write_dae_z_up(box, dae)
    dae.write_text(dae.read_text().replace("<asset>", '<asset><unit meter="0.001"/>', 1))
    urdf = tmp_path / "one.urdf"
    urdf.write_text(
        """<robot name="one"><link name="base_link"/><link name="arm">
        <collision><geometry><mesh filename="box.dae"/></geometry></collision></link>
        <joint name="j" type="revolute"><parent link="base_link"/><child link="arm"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
        </robot>"""
    )
    robot = Robot(str(urdf), "arm")
    assert robot.collision_meshes == ["arm: one::Mesh"] or len(robot.collision_meshes) == 1
    (obj,) = (tmp_path / "cache" / "meshes").glob("*.obj")
    extent = np.ptp(obj_vertices(obj), axis=0)
    np.testing.assert_allclose(extent, [0.1, 0.2, 0.3], atol=1e-9)


def test_report_draws_the_vendor_meshes(package, tmp_path, caplog):
    """Visual DAE meshes go to Meshcat as they are, STL ones as their OBJ: Drake's
    Meshcat warns of no mesh it cannot draw."""
    from drakerelax.report import scene_html

    xacro, resources = package
    scenario = dr.scenario_from_yaml(sweep_scenario(xacro, resources), base_dir=tmp_path)
    result = dr.optimize(scenario, "minimax", max_evaluations=1)
    with caplog.at_level(logging.WARNING):
        html = scene_html(result, scenario)
    assert len(html) > 10_000
    assert not [r for r in caplog.records if "will not be visualized" in r.getMessage()]


@pytest.mark.parametrize(
    "filename, expected",
    [
        (
            "package://nowhere_support/meshes/visual/" + "long_name_" * 12 + "link_1.dae",
            r"unknown package 'nowhere_support'.*robot\.packages: \{nowhere_support: FOLDER\}",
        ),
        ("meshes/missing.stl", "No such file or directory|file not found"),
    ],
)
def test_a_mesh_that_cannot_be_found_is_named_whole(tmp_path, filename, expected):
    urdf = tmp_path / "one.urdf"
    urdf.write_text(
        f"""<robot name="one"><link name="base_link"/><link name="arm">
        <visual name="shell"><geometry><mesh filename="{filename}"/></geometry></visual>
        </link><joint name="j" type="revolute"><parent link="base_link"/><child link="arm"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
        </robot>"""
    )
    with pytest.raises(dr.DrakeRelaxError) as caught:
        Robot(str(urdf), "arm")
    message = str(caught.value)
    assert "\n" not in message and re.search(expected, message)
    assert filename.split("/")[-1] in message and (
        filename.startswith("meshes/") or filename in message  # the URL whole, however long
    )


def test_collision_meshes_are_said_to_be_convex_hulls(package, tmp_path):
    """With a clearance check, the start notes say that Drake's signed distances see the
    collision meshes as convex hulls (the search's sphere model of meshes is issue 21's
    other part; the note is composed here on the robot's own mesh list)."""
    from types import SimpleNamespace

    from drakerelax.search.notes import start_notes

    xacro, resources = package
    scenario = dr.scenario_from_yaml(sweep_scenario(xacro, resources), base_dir=tmp_path)
    initial = SimpleNamespace(feasibility=SimpleNamespace(violations=[]))
    with_clearance = start_notes(scenario, SimpleNamespace(clearance=object()), initial)
    (note,) = with_clearance
    assert note.startswith("clearance: 7 collision meshes (base_link: ") and "convex hulls" in note
    assert start_notes(scenario, SimpleNamespace(clearance=None), initial) == []
