"""A vendor-style robot description, written into a folder by the tests (and by
benchmarks/bench_vendor_model.py): a KR 210-class arm laid out as a ROS-Industrial
support package is released.

    src/kuka_kr210_support/package.xml
    src/kuka_kr210_support/urdf/kr210l150.xacro         top level: prefix argument
    src/kuka_kr210_support/urdf/kr210l150_macro.xacro   the macro; $(find kuka_resources)
    src/kuka_kr210_support/meshes/kr210l150/collision/link_N.stl   binary and ASCII STL
    src/kuka_kr210_support/meshes/kr210l150/visual/link_N.dae|stl
    src/kuka_resources/package.xml, urdf/common_materials.xacro     a second package

The kinematics are the bundled carm_robot's (a KR 210-like arm): base_link, link_1 ..
link_6, ``tool0`` on link_6 with +z along axis 6 (ROS-I's convention), and ``base``
(KUKA's $ROBROOT) as the *child* of base_link by a fixed joint; no acceleration limits,
as in every vendor URDF. Nothing here is copied from a vendor's files.
"""

from pathlib import Path

import numpy as np
import trimesh

SUPPORT = "kuka_kr210_support"
RESOURCES = "kuka_resources"
#: (name, parent xyz of the joint, axis, lower, upper, velocity), as carm_robot.urdf.
JOINTS = [
    ("joint_a1", (0, 0, 0), (0, 0, 1), -3.228859, 3.228859, 1.832596),
    ("joint_a2", (0.35, 0, 0.675), (0, 1, 0), -0.872665, 1.483530, 1.762783),
    ("joint_a3", (0, 0, 1.15), (0, 1, 0), -3.665191, 1.361357, 1.867502),
    ("joint_a4", (0.5, 0, 0.041), (1, 0, 0), -6.108652, 6.108652, 2.373648),
    ("joint_a5", (0.7, 0, 0), (0, 1, 0), -2.181662, 2.181662, 2.251475),
    ("joint_a6", (0.215, 0, 0), (1, 0, 0), -6.108652, 6.108652, 3.595378),
]
#: A box per link (centre, size) in the link's frame: the meshes' shapes.
LINK_BOXES = {
    "base_link": ((0, 0, 0.2), (0.8, 0.8, 0.4)),
    "link_1": ((0.15, 0, 0.4), (0.5, 0.5, 0.5)),
    "link_2": ((0, 0, 0.575), (0.3, 0.3, 1.3)),
    "link_3": ((0.25, 0, 0.041), (0.5, 0.3, 0.3)),
    "link_4": ((0.35, 0, 0), (0.7, 0.2, 0.2)),
    "link_5": ((0.1, 0, 0), (0.2, 0.15, 0.15)),
    "link_6": ((0.02, 0, 0), (0.04, 0.16, 0.16)),
}


def _box(link):
    centre, size = LINK_BOXES[link]
    mesh = trimesh.creation.box(size)
    mesh.apply_translation(centre)
    return mesh


def write_dae_z_up(mesh, path):
    """COLLADA as ROS descriptions ship it: metres, Z up."""
    text = trimesh.exchange.dae.export_collada(mesh).decode()
    Path(path).write_text(text.replace("<up_axis>Y_UP</up_axis>", "<up_axis>Z_UP</up_axis>"))


def write_meshes(support):
    """Collision STL (binary for odd links, ASCII for even), visual DAE or STL."""
    root = support / "meshes" / "kr210l150"
    (root / "collision").mkdir(parents=True, exist_ok=True)
    (root / "visual").mkdir(parents=True, exist_ok=True)
    visual = {}
    for k, link in enumerate(LINK_BOXES):
        mesh = _box(link)
        path = root / "collision" / f"{link}.stl"
        if k % 2:
            path.write_bytes(trimesh.exchange.stl.export_stl(mesh))
        else:
            path.write_text(trimesh.exchange.stl.export_stl_ascii(mesh))
        suffix = "dae" if k % 2 == 0 else "stl"
        if suffix == "dae":
            write_dae_z_up(mesh, root / "visual" / f"{link}.dae")
        else:
            (root / "visual" / f"{link}.stl").write_bytes(trimesh.exchange.stl.export_stl(mesh))
        visual[link] = suffix
    return visual


def _package_xml(name):
    return f"""<?xml version="1.0"?>
<package format="2">
  <name>{name}</name>
  <version>0.1.0</version>
  <description>Test fixture written by drakerelax's tests.</description>
  <maintainer email="tests@example.invalid">tests</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
</package>
"""


def _link(link, visual_suffix):
    mesh = f"package://{SUPPORT}/meshes/kr210l150"
    return f"""
    <link name="${{prefix}}{link}">
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry><mesh filename="{mesh}/visual/{link}.{visual_suffix}"/></geometry>
        <xacro:material_kuka_orange/>
      </visual>
      <collision>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry><mesh filename="{mesh}/collision/{link}.stl"/></geometry>
      </collision>
    </link>"""


def macro_text(visual):
    links = "".join(_link(link, visual[link]) for link in LINK_BOXES)
    joints = []
    parents = list(LINK_BOXES)
    for k, (name, xyz, axis, lower, upper, velocity) in enumerate(JOINTS):
        joints.append(
            f"""
    <joint name="${{prefix}}{name}" type="revolute">
      <origin xyz="{" ".join(map(str, xyz))}" rpy="0 0 0"/>
      <parent link="${{prefix}}{parents[k]}"/>
      <child link="${{prefix}}{parents[k + 1]}"/>
      <axis xyz="{" ".join(map(str, axis))}"/>
      <limit effort="0" lower="{lower}" upper="{upper}" velocity="{velocity}"/>
    </joint>"""
        )
    return f"""<?xml version="1.0"?>
<robot xmlns:xacro="http://wiki.ros.org/xacro">
  <xacro:include filename="$(find {RESOURCES})/urdf/common_materials.xacro"/>
  <xacro:macro name="kuka_kr210l150" params="prefix">{links}{"".join(joints)}
    <!-- ROS-I: tool0 on the flange, +z along axis 6; base = KUKA's $ROBROOT -->
    <link name="${{prefix}}tool0"/>
    <joint name="${{prefix}}joint_a6-tool0" type="fixed">
      <parent link="${{prefix}}link_6"/>
      <child link="${{prefix}}tool0"/>
      <origin xyz="0 0 0" rpy="0 ${{radians(90)}} 0"/>
    </joint>
    <link name="${{prefix}}base"/>
    <joint name="${{prefix}}base_link-base" type="fixed">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <parent link="${{prefix}}base_link"/>
      <child link="${{prefix}}base"/>
    </joint>
  </xacro:macro>
</robot>
"""


TOP_LEVEL = f"""<?xml version="1.0"?>
<robot name="kuka_kr210l150" xmlns:xacro="http://wiki.ros.org/xacro">
  <xacro:arg name="prefix" default=""/>
  <xacro:include filename="$(find {SUPPORT})/urdf/kr210l150_macro.xacro"/>
  <xacro:kuka_kr210l150 prefix="$(arg prefix)"/>
</robot>
"""

MATERIALS = """<?xml version="1.0"?>
<robot xmlns:xacro="http://wiki.ros.org/xacro">
  <xacro:macro name="material_kuka_orange">
    <material name="kuka_orange"><color rgba="0.96 0.47 0.13 1.0"/></material>
  </xacro:macro>
</robot>
"""


def write_package(root):
    """Write the two packages under ``root/src``; return (xacro file, resources folder)."""
    src = Path(root) / "src"
    support, resources = src / SUPPORT, src / RESOURCES
    (support / "urdf").mkdir(parents=True, exist_ok=True)
    (resources / "urdf").mkdir(parents=True, exist_ok=True)
    (support / "package.xml").write_text(_package_xml(SUPPORT))
    (resources / "package.xml").write_text(_package_xml(RESOURCES))
    (resources / "urdf" / "common_materials.xacro").write_text(MATERIALS)
    visual = write_meshes(support)
    (support / "urdf" / "kr210l150_macro.xacro").write_text(macro_text(visual))
    top = support / "urdf" / "kr210l150.xacro"
    top.write_text(TOP_LEVEL)
    return top, resources


#: The bundled C-arm robot's X-ray source in its flange frame, which is tool0 here.
XRAY_SOURCE_XYZ = [0.9, -0.75, 0.3]
XRAY_SOURCE_RPY_DEG = [-45.0, -90.0, -45.0]


def sweep_scenario(xacro, resources, duration=10.0, method="minimax", extra=""):
    """Case A's C-arm sweep (21 cones, ±100°) on the vendor package: base_frame ``base``,
    the X-ray source as ``robot.tool`` on ``tool0``."""
    return f"""
name: kr210_vendor_sweep
robot:
  model: {xacro}
  packages: {{{RESOURCES}: {resources}}}
  base_frame: base
  tool: {{parent: tool0, xyz: {XRAY_SOURCE_XYZ}, rpy_deg: {XRAY_SOURCE_RPY_DEG}, name: xray}}
  q_seed: [0.131, -0.309, 0.247, -1.129, 0.145, 0.95]
  acceleration_limits: [2.5, 2.5, 2.5, 7.0, 7.0, 10.0]
{extra}
path:
  - cone_arc:
      isocenter: [1.7, 0.0, 1.0]
      radius: 0.75
      axis: [1.0, 0.0, 0.0]
      zero_direction: [0.0, 0.0, -1.0]
      start_deg: -100
      stop_deg: 100
      step_deg: 10
      distance_tolerance: 0.02
      angle_tolerance_deg: 6
      x_hint: [1.0, 0.0, 0.0]
motion_law:
  trapezoidal: {{duration: {duration}, accel_fraction: 0.2, nodes: 11}}
cost: max_joint_jerk
sample_rate_hz: 250
optimizer: {{method: {method}}}
"""


def binary_stl_vertices(path):
    """The vertices of a binary STL file, read with numpy alone (50-byte records)."""
    data = Path(path).read_bytes()
    count = int(np.frombuffer(data[80:84], "<u4")[0])
    records = np.frombuffer(
        data[84 : 84 + 50 * count],
        dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]),
    )
    return records["v"].reshape(-1, 3).astype(float)


def ascii_stl_vertices(path):
    rows = [line.split()[1:] for line in Path(path).read_text().splitlines() if "vertex" in line]
    return np.array(rows, float)


def obj_vertices(path):
    rows = [line.split()[1:4] for line in Path(path).read_text().splitlines() if line[:2] == "v "]
    return np.array(rows, float)


def vendor_robot(package, **options):
    """The package's robot on ``base``, with the X-ray source as its tool on tool0."""
    from pydrake.math import RigidTransform, RollPitchYaw

    from drakerelax.robot import Robot
    from drakerelax.robot.tool import Tool

    xacro, resources = package
    X = RigidTransform(RollPitchYaw(np.radians(XRAY_SOURCE_RPY_DEG)), np.array(XRAY_SOURCE_XYZ))
    options.setdefault("packages", {RESOURCES: str(resources)})
    return Robot(str(xacro), None, "base", tool=Tool("tool0", X, "xray"), **options)
