"""Collision spheres generated from any geometry, checked independently.

For a box, a cylinder and a mesh (written as a binary STL, converted to OBJ with
trimesh, read by Drake, which takes its convex hull): every sampled point of the solid
(surface, edges, corners, interior) lies inside some sphere, and every sampled point of
every sphere lies within the tolerance of the solid, by closed-form distances (box,
cylinder) and trimesh's brute-force closest points on the hull (the mesh). Then the
clearance model of a robot built of such shapes against Drake's own signed distances,
the cache, and the hand-placed spheres of a model kept as they are.
"""

import numpy as np
import pytest
import trimesh
from pydrake.geometry import Box, Cylinder, Mesh

import drakerelax as dr
from drakerelax.check import sphere_cover
from drakerelax.check.clearance import SphereModel, scene_graph_clearance
from drakerelax.check.solids import solid_of
from drakerelax.robot.obstacles import SphereSpec, obstacle

TOL = 0.01
RNG = np.random.default_rng(0)


@pytest.fixture(autouse=True)
def private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DRAKERELAX_CACHE_DIR", str(tmp_path / "cache"))


def _directions(n):
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = np.pi * (1 + 5**0.5) * k
    return np.column_stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z])


def _sphere_points(centres, radii, n=96):
    return (centres[:, None, :] + radii[:, None, None] * _directions(n)[None]).reshape(-1, 3)


def _assert_contained(points, centres, radii):
    gap = np.min(np.linalg.norm(points[:, None] - centres[None], axis=2) - radii[None], axis=1)
    assert gap.max() <= 1e-12, f"a point of the solid is {gap.max():.3g} m outside every sphere"


def _assert_within(excess, tol=TOL):
    assert excess.max() <= tol + 1e-9, f"a sphere reaches {excess.max():.4g} m beyond the solid"
    assert excess.max() > 0.5 * tol  # the cover uses its tolerance: the check is not vacuous


def test_box():
    size = np.array([0.3, 0.2, 0.1])
    centres, radii = sphere_cover.sphere_cover(solid_of(Box(*size)), TOL)
    h = size / 2
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
    faces = RNG.uniform(-h, h, (6000, 3))
    axis = RNG.integers(0, 3, 6000)
    faces[np.arange(6000), axis] = h[axis] * RNG.choice([-1, 1], 6000)
    edges = RNG.uniform(-h, h, (3000, 3))
    for k in range(3):  # two coordinates on their bounds: the 12 edges
        rows = slice(1000 * k, 1000 * (k + 1))
        for j in (k, (k + 1) % 3):
            edges[rows, j] = h[j] * RNG.choice([-1, 1], 1000)
    interior = RNG.uniform(-h, h, (2000, 3))
    _assert_contained(np.vstack([corners, faces, edges, interior]), centres, radii)
    p = _sphere_points(centres, radii)
    _assert_within(np.linalg.norm(np.maximum(np.abs(p) - h, 0.0), axis=1))
    assert len(radii) < 400


def test_cylinder():
    radius, length = 0.05, 0.3
    centres, radii = sphere_cover.sphere_cover(solid_of(Cylinder(radius, length)), TOL)
    n = 6000
    angle = RNG.uniform(0, 2 * np.pi, n)
    side = np.column_stack(
        [radius * np.cos(angle), radius * np.sin(angle), RNG.uniform(-1, 1, n) * length / 2]
    )
    rho = radius * np.sqrt(RNG.uniform(0, 1, n))
    caps = np.column_stack(
        [rho * np.cos(angle), rho * np.sin(angle), RNG.choice([-1, 1], n) * length / 2]
    )
    rims = np.column_stack([side[:, :2], RNG.choice([-1, 1], n) * length / 2])
    interior = np.column_stack([caps[:, :2], RNG.uniform(-1, 1, n) * length / 2])
    _assert_contained(np.vstack([side, caps, rims, interior]), centres, radii)
    p = _sphere_points(centres, radii)
    radial = np.maximum(np.hypot(p[:, 0], p[:, 1]) - radius, 0.0)
    axial = np.maximum(np.abs(p[:, 2]) - length / 2, 0.0)
    _assert_within(np.hypot(radial, axial))


@pytest.fixture
def mesh_obj(tmp_path):
    """A lumpy convex-ish solid written as binary STL, converted to OBJ by trimesh (as the
    model loader does for Drake, which reads no STL), and its convex hull."""
    blob = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    blob.vertices = (
        blob.vertices * [0.12, 0.07, 0.05] * RNG.uniform(0.85, 1.15, (len(blob.vertices), 1))
    )
    stl = tmp_path / "link.stl"
    blob.export(stl)
    assert stl.read_bytes()[:80] != b"solid"  # binary
    obj = tmp_path / "link.obj"
    trimesh.load(stl).export(obj)
    return obj, trimesh.load(stl).convex_hull


def _outside_hull_distance(hull, points):
    """Distance of points beyond the convex hull (0 inside), by brute-force closest
    points on its triangles (trimesh, no spatial index)."""
    normal, origin = hull.face_normals, hull.triangles[:, 0]
    outside = np.any(np.einsum("fk,nfk->nf", normal, points[:, None] - origin[None]) > 0, axis=1)
    distance = np.zeros(len(points))
    if outside.any():
        _, d, _ = trimesh.proximity.closest_point_naive(hull, points[outside])
        distance[outside] = d
    return distance


def test_mesh(mesh_obj):
    obj, hull = mesh_obj
    centres, radii = sphere_cover.sphere_cover(solid_of(Mesh(str(obj), 1.0)), TOL)
    surface = trimesh.sample.sample_surface(hull, 8000, seed=1)[0]
    inside = RNG.dirichlet(np.full(len(hull.vertices), 0.3), 3000) @ hull.vertices
    _assert_contained(np.vstack([surface, hull.vertices, inside]), centres, radii)
    _assert_within(_outside_hull_distance(hull, _sphere_points(centres, radii, 48)))


def test_cache_is_used_and_keyed_by_tolerance(monkeypatch, tmp_path):
    solid = solid_of(Box(0.2, 0.1, 0.1))
    first = sphere_cover.cached_cover(solid, TOL)
    assert len(list((tmp_path / "cache" / "spheres").glob("*.npz"))) == 1

    def fail(*args):
        raise AssertionError("computed again")

    monkeypatch.setattr(sphere_cover, "sphere_cover", fail)
    again = sphere_cover.cached_cover(solid_of(Box(0.2, 0.1, 0.1)), TOL)
    np.testing.assert_array_equal(again[0], first[0])
    with pytest.raises(AssertionError, match="computed again"):
        sphere_cover.cached_cover(solid, 0.02)


ARM = """<?xml version="1.0"?>
<robot name="shapes">
  <link name="base"/>
  <link name="upper">
    <inertial><mass value="1"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="upper_box"><origin xyz="0.25 0 0" rpy="0.3 0 0"/>
      <geometry><box size="0.5 0.12 0.08"/></geometry></collision>
    <collision name="elbow_ball"><origin xyz="0.5 0 0"/>
      <geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <link name="fore">
    <inertial><mass value="1"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="fore_cylinder"><origin xyz="0.2 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.04" length="0.4"/></geometry></collision>
    <collision name="hand_mesh"><origin xyz="0.45 0 0"/>
      <geometry><mesh filename="MESH"/></geometry></collision>
  </link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="2" effort="1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="fore"/><child link="tool"/><origin xyz="0.55 0 0"/>
  </joint>
</robot>
"""


def test_clearance_model_of_shapes_against_drake(mesh_obj, tmp_path):
    """The search's sphere distances are Drake's less at most the tolerance, never more;
    the hand-placed sphere is kept as it is."""
    obj, _ = mesh_obj
    path = tmp_path / "shapes.urdf"
    path.write_text(ARM.replace("MESH", str(obj)))
    balls = [
        obstacle("sphere", SphereSpec(name=f"ball{k}", position=p, radius=0.1), "e")
        for k, p in enumerate([[0.58, 0.39, 0.15], [0.06, 0.87, -0.45], [-0.3, 0.9, 0.3]])
    ]
    robot = dr.Robot(path, "tool", base_frame="base", obstacles=balls)
    model = SphereModel(robot, 0.05, self_collision=False)
    assert sorted(model.geometry.covered) == ["fore_cylinder", "hand_mesh", "upper_box"]
    kept = [r for r, name in zip(model.radii, model.sphere_names) if name == "elbow_ball"]
    assert kept == [0.07]
    Q = np.column_stack([np.linspace(-1.5, 2.5, 161), np.linspace(-1.2, 1.2, 161)])
    spheres, pairs = model.sample_distances(Q)
    closest = {robot_part for robot_part, _ in pairs}
    assert {"upper_box", "fore_cylinder", "hand_mesh"} <= closest  # each shape is compared
    drake, _, _ = scene_graph_clearance(robot, Q, np.arange(len(Q)), 0.05, False, horizon=5.0)
    assert np.all(spheres <= drake + 1e-9)
    assert np.all(spheres >= drake - TOL - 1e-9)
    assert np.min(drake) < 0.05  # the path comes close: the comparison means something
    assert "at most 10 mm beyond" in model.geometry.note()
