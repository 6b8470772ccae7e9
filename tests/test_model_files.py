"""A model names only files it may: ``package://`` confined to its package (``..``
refused, the size bounded for a package file too), meshes read only from inside their
package or the model's folder with symlinks resolved (a ``secret.obj`` linked to
another file never reaches Drake, so never a report), and mesh sizes bounded unread."""

import os

import pytest

from drakerelax.errors import ModelError
from drakerelax.robot.robot import Robot

URDF = """<?xml version="1.0"?>
<robot name="one">
  <link name="base_link"/>
  <link name="arm">
    <visual><geometry><mesh filename="{mesh}"/></geometry></visual>
  </link>
  <joint name="j" type="revolute">
    <parent link="base_link"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
"""
OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def _model(folder, mesh):
    path = folder / "one.urdf"
    path.write_text(URDF.format(mesh=mesh))
    return path


def test_a_mesh_inside_the_model_folder_loads(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "arm.obj").write_text(OBJ)
    robot = Robot(str(_model(tmp_path, "meshes/arm.obj")), "arm")
    assert robot.joint_names == ["j"]


@pytest.mark.parametrize("kind", ["symlink out", "dotdot", "absolute", "file url", "other url"])
def test_a_mesh_outside_the_model_folder_is_refused(tmp_path, kind):
    secret = tmp_path / "secret.txt"
    secret.write_text("password=hunter2\n")
    model_dir = tmp_path / "model"
    model_dir.mkdir()
    if kind == "symlink out":
        os.symlink(secret, model_dir / "secret.obj")
        mesh = "secret.obj"
    else:
        mesh = {
            "dotdot": "../secret.txt",
            "absolute": str(secret),
            "file url": f"file://{secret}",
            "other url": "https://example.com/arm.obj",
        }[kind]
    with pytest.raises(ModelError) as error:
        Robot(str(_model(model_dir, mesh)), "arm")
    message = str(error.value)
    assert "\n" not in message and "hunter2" not in message
    assert "outside the model's folder" in message or "only package://" in message


def test_a_mesh_size_is_bounded_before_reading(tmp_path, monkeypatch):
    import drakerelax.robot.confinement as model_files

    (tmp_path / "arm.obj").write_text(OBJ)
    monkeypatch.setattr(model_files, "MAX_MESH_BYTES", len(OBJ) - 1)
    with pytest.raises(ModelError, match="more than the .* allowed"):
        Robot(str(_model(tmp_path, "arm.obj")), "arm")


@pytest.mark.parametrize(
    "url",
    [
        "package://drakerelax/../../../x.urdf",
        "package://drakerelax/robots/../robots/ur5e.urdf",
        "package://drakerelax//robots/ur5e.urdf",
        "package://drakerelax/./robots/ur5e.urdf",
    ],
)
def test_package_urls_are_confined_to_their_package(url):
    with pytest.raises(ModelError, match="inside its package") as error:
        Robot(url, "tool0")
    assert "\n" not in str(error.value)


def test_a_package_model_has_the_size_limit_too(monkeypatch):
    import drakerelax.robot.confinement as model_files

    monkeypatch.setattr(model_files, "MAX_MODEL_BYTES", 1000)
    with pytest.raises(ModelError, match="ur5e.urdf.* more than the 1,000 allowed"):
        Robot("package://drakerelax/robots/ur5e.urdf", "tool0")
