"""The report's 3D scene: Drake's Meshcat, exported as one standalone HTML document.

The robot model is loaded twice into one diagram with a scene graph (the shared loader
of :mod:`drakerelax.robot.resources`): the robot follows the optimised trajectory and a
translucent copy (the "ghost") the initial one, both recorded into one Meshcat animation
at real time by a ``MeshcatVisualizer``. Each via-volume draws its own glyphs (its true
shape as a translucent mesh, approach-axis cones); tool paths are polylines and thin
tubes. ``Meshcat.StaticHtml()`` inlines three.js and the whole scene. The Meshcat server
listens on an ephemeral port on localhost only while the scene is built, and is shut
down (its thread joined) before the scene is returned.
"""

import gc
import html
import logging
import math
import re

import numpy as np

from drakerelax.report.meshes import tube_mesh
from drakerelax.report.source import scenario_of
from drakerelax.robot.obstacles import add_obstacles

#: Frames per second of the recorded animation (it plays back at real time).
ANIMATION_FPS = 30
#: Opacity of the ghost robot that follows the initial trajectory.
GHOST_OPACITY = 0.25

#: Colours (r, g, b, a) of the scene by role; the page's legend repeats them.
COLOURS = {
    "volume": (0.20, 0.55, 1.00, 0.30),
    "ball": (0.65, 0.30, 0.95, 0.30),
    "axis_cone": (0.95, 0.75, 0.10, 0.45),
    "axis": (0.90, 0.60, 0.00, 1.0),
    "nominal_path": (0.10, 0.10, 0.10, 1.0),
    "optimised_path": (0.00, 0.75, 0.25, 1.0),
    "nominal_point": (0.30, 0.30, 0.30, 1.0),
    "optimised_point": (0.00, 0.60, 0.20, 1.0),
    "target": (0.90, 0.10, 0.10, 1.0),
}


def new_meshcat():
    """A Meshcat server on localhost, on a free port the OS picks (never a taken one)."""
    from pydrake.geometry import Meshcat, MeshcatParams

    params = MeshcatParams()
    params.host = "localhost"
    params.port = 0
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)  # not "Meshcat listening at ..." for a report
    try:
        return Meshcat(params)
    finally:
        drake_log.setLevel(level)


def scene_html(result, scenario):
    """The Meshcat scene of the result as a standalone HTML document (a string)."""
    return scene_and_roles(result, scenario)[0]


def scene_and_roles(result, scenario):
    """The scene document and the colour roles of the volume glyphs it draws."""
    try:
        document, roles = _build_scene(result, scenario)
        return _offline(document), roles
    finally:
        # The diagram, the visualizer and the contexts form reference cycles that keep
        # the Meshcat object, its server thread and its port alive; collect them now.
        gc.collect()


def _build_scene(result, scenario):
    meshcat = new_meshcat()
    _animate_robots(meshcat, result, scenario)
    scale = _scene_scale(result, scenario)
    roles = draw_volumes(meshcat, scenario.volumes, scale)
    _draw_paths(meshcat, result, scenario, scale)
    _set_camera(meshcat, result, scenario)
    return meshcat.StaticHtml(), roles


#: Absolute URLs in the exported document. Only three.js/meshcat code references any:
#: the WebXR help page and the WebXR controller-model CDN (used only in a VR session),
#: and two comments. The XHTML namespace is an identifier, never fetched.
_URL = re.compile(r"https?://(?!www\.w3\.org/)[^\s\"'`<>()]*")


def _offline(document):
    """The exported scene with every external URL neutralised, so the file never
    reaches out of the machine, even from a code path that a report does not use."""
    return _URL.sub("#", document)


def _robot_diagram(scenario, prefixes):
    """A RobotDiagramBuilder holding one copy of the scenario's robot per prefix, each
    welded like the scenario's robot; returns (builder, instances)."""
    from pydrake.planning import RobotDiagramBuilder

    robot = scenario.robot
    builder = RobotDiagramBuilder(time_step=0.0)
    plant = builder.plant()
    instances = [robot.add_to(plant, prefix) for prefix in prefixes]
    add_obstacles(plant, robot.obstacles)
    plant.Finalize()
    return builder, instances


def _animate_robots(meshcat, result, scenario):
    """Record the optimised trajectory and, on the ghost, the initial one."""
    from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role

    trajectories = [("optimised", result.trajectory)]
    if result.initial_trajectory is not None:
        trajectories.append(("initial", result.initial_trajectory))
    robots, instances = _robot_diagram(scenario, [name for name, _ in trajectories])
    plant, scene_graph, builder = robots.plant(), robots.scene_graph(), robots.builder()
    params = MeshcatVisualizerParams()
    params.role = Role.kIllustration
    params.prefix = "robot"
    params.publish_period = 1.0 / ANIMATION_FPS
    # One visualizer: Meshcat holds one animation, and a second recording visualizer
    # (say, of the collision geometry) replaces the first's (and crashed on the second
    # scene of a process, measured).
    visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
    diagram = robots.Build()  # never the inner builder's Build(): Drake forbids it
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    # Each robot copy is one model instance with all its joints (a URDF is one).
    times = np.arange(int(math.floor(result.duration_s * ANIMATION_FPS + 1e-9)) + 1) / ANIMATION_FPS
    if times[-1] < result.duration_s - 1e-9:
        times = np.append(times, result.duration_s)
    positions = [trajectory.positions(times) for _, trajectory in trajectories]

    def publish(k):
        for added, q in zip(instances, positions):
            plant.SetPositions(plant_context, added[0], q[k])
        context.SetTime(float(times[k]))
        diagram.ForcedPublish(context)

    publish(0)  # the still scene, before the animation plays
    animation = visualizer.StartRecording(set_transforms_while_recording=False)
    for k in range(len(times)):
        publish(k)
    visualizer.StopRecording()
    animation.set_autoplay(True)
    visualizer.PublishRecording()
    if len(trajectories) > 1:
        meshcat.SetProperty("/drake/robot/initial", "modulated_opacity", GHOST_OPACITY)


def _scene_scale(result, scenario):
    """A length for glyphs: a tenth of the tool path's extent (at least 5 cm)."""
    p = scenario.robot.tool_positions(np.array([v.q for v in result.via_points]))
    extent = float(np.max(np.ptp(p, axis=0))) if len(p) > 1 else 0.0
    return max(0.05, 0.1 * extent)


def _rgba(key):
    from pydrake.geometry import Rgba

    return Rgba(*COLOURS[key])


def draw_volumes(meshcat, volumes, scale):
    """Draw each volume's own glyphs; return the colour roles drawn (for the legend)."""
    from pydrake.geometry import Sphere
    from pydrake.math import RigidTransform

    targets, roles = [], set()
    for i, volume in enumerate(volumes):
        path = f"/volumes/{i:03d}_{volume.kind}"
        for glyph in volume.glyphs(scale):
            if glyph.kind == "target":
                targets.append(glyph.points[0])
                continue
            roles.add(glyph.role)
            key = f"{path}/{glyph.name}"
            if glyph.kind == "mesh":
                meshcat.SetTriangleMesh(key, glyph.points.T, glyph.faces.T, _rgba(glyph.role))
            else:
                meshcat.SetLine(key, glyph.points.T, 2.0, _rgba(glyph.role))
    for k, p in enumerate(_unique_points(targets)):
        meshcat.SetObject(f"/targets/{k}", Sphere(0.02), _rgba("target"))
        meshcat.SetTransform(f"/targets/{k}", RigidTransform(p))
    if targets:
        roles.add("target")
    return roles


def _unique_points(points, tol=1e-9):
    unique = []
    for p in points:
        if not any(np.linalg.norm(p - q) <= tol for q in unique):
            unique.append(np.asarray(p, float))
    return unique


def _draw_paths(meshcat, result, scenario, scale):
    from pydrake.geometry import Sphere
    from pydrake.math import RigidTransform

    robot = scenario.robot
    entries = [("optimised", result.trajectory, result.via_points)]
    if result.initial_trajectory is not None:
        entries.append(("nominal", result.initial_trajectory, result.initial_via_points))
    for name, trajectory, points in entries:
        t = np.linspace(0.0, trajectory.duration, 600)
        p = robot.tool_positions(trajectory.positions(t))
        meshcat.SetLine(f"/paths/{name}/line", p.T, 3.0, _rgba(f"{name}_path"))
        # WebGL draws lines one pixel wide whatever the width asked: a thin tube as well.
        vertices, faces = tube_mesh(p, radius=0.04 * scale)
        meshcat.SetTriangleMesh(f"/paths/{name}/tube", vertices.T, faces.T, _rgba(f"{name}_path"))
        for point in points or []:
            key = f"/paths/{name}_via_points/{point.index:03d}"
            meshcat.SetObject(key, Sphere(0.12 * scale), _rgba(f"{name}_point"))
            meshcat.SetTransform(key, RigidTransform(np.asarray(point.position, float)))


def _set_camera(meshcat, result, scenario):
    """Look at the whole workcell: every body origin over the motion and the tool path."""
    robot = scenario.robot
    t = np.linspace(0.0, result.duration_s, 7)
    points = [
        robot.tool_positions(result.trajectory.positions(np.linspace(0.0, result.duration_s, 50)))
    ]
    context = robot.plant.CreateDefaultContext()
    bodies = [
        robot.plant.get_body(index)
        for index in robot.plant.GetBodyIndices(robot.tool_frame.body().model_instance())
    ]
    for q in result.trajectory.positions(t):
        robot.plant.SetPositions(context, q)
        points.append([body.EvalPoseInWorld(context).translation() for body in bodies])
    points = np.vstack(points)
    target = 0.5 * (points.min(axis=0) + points.max(axis=0))
    extent = max(float(np.max(np.linalg.norm(points - target, axis=1))), 0.3)
    direction = np.array([1.0, -0.9, 0.6])
    x, y, z = target + 2.2 * extent * direction / np.linalg.norm(direction)
    # The orbit controls turn the default camera about its target; its position is in
    # three.js's y-up frame, the target (SetCameraTarget) in Drake's z-up world.
    meshcat.SetProperty("/Cameras/default/rotated/<object>", "position", [x, z, -y])
    meshcat.SetCameraTarget(target)


def scene_iframe(result, scenario=None, height=600):
    """The Meshcat scene as an ``<iframe srcdoc>`` HTML snippet (for a notebook cell)."""
    scene = scene_html(result, scenario_of(result, scenario))
    # In a <div>: IPython warns about bare <iframe> HTML (it suggests its IFrame, which
    # needs a URL; this scene has none, it is the document itself).
    return (
        f'<div><iframe style="width: 100%; height: {int(height)}px; border: 0" '
        f'srcdoc="{html.escape(scene, quote=True)}"></iframe></div>'
    )
