"""The HTML report of a result: a Drake Meshcat scene, the paper's plots and a summary.

:func:`write_report` writes one self-contained file that opens offline: no CDN, no
server, no external URL. It reads a :class:`~drakerelax.results.Result` and its
:class:`~drakerelax.scenario.Scenario` and never re-runs the optimisation; it only
recomputes forward kinematics to draw the tool paths.

The 3D scene is Drake's own Meshcat (``pydrake.geometry.Meshcat``): the robot model,
re-parsed into a plant *with* a SceneGraph (the :class:`~drakerelax.robot.Robot` plant
has none) and drawn by a ``MeshcatVisualizer``; a second, translucent copy of the robot
(the "ghost") follows the initial trajectory; both are recorded into one Meshcat
animation at real time. Via-volumes are translucent meshes of their true shape, paths
are polylines. ``Meshcat.StaticHtml()`` inlines three.js and the whole scene; the page
embeds that document in an ``<iframe srcdoc>``. The Meshcat server listens on an
ephemeral port on localhost only while the scene is built, and is shut down (its thread
joined) before :func:`write_report` returns.

Plots are matplotlib figures (no pyplot state) embedded as PNG data URIs.
"""

import base64
import gc
import html
import io
import logging
import math
import re
import time
from pathlib import Path

import numpy as np

from drakerelax.errors import DrakeRelaxError
from drakerelax.results import write_atomically
from drakerelax.robot import PACKAGE_NAME, models_dir
from drakerelax.volumes import FixedPose, PoseBall, TruncatedCone

#: Frames per second of the recorded animation (it plays back at real time).
ANIMATION_FPS = 30
#: Opacity of the ghost robot that follows the initial trajectory.
GHOST_OPACITY = 0.25

# Colours (r, g, b, a) of the scene; the page's legend repeats them.
_COLOURS = {
    "volume": (0.20, 0.55, 1.00, 0.30),
    "ball": (0.65, 0.30, 0.95, 0.30),
    "axis_cone": (0.95, 0.75, 0.10, 0.45),
    "nominal_path": (0.10, 0.10, 0.10, 1.0),
    "optimised_path": (0.00, 0.75, 0.25, 1.0),
    "nominal_point": (0.30, 0.30, 0.30, 1.0),
    "optimised_point": (0.00, 0.60, 0.20, 1.0),
    "target": (0.90, 0.10, 0.10, 1.0),
}


# --- the page ---------------------------------------------------------------------------
def write_report(result, path, scenario=None):
    """Write the HTML report of ``result`` to ``path`` (one self-contained file).

    Parameters
    ----------
    result : Result
    path : str or Path
        The file to write (``report.html``); folders are created.
    scenario : Scenario, optional
        The scenario the result was optimised from (default: the one the result keeps,
        ``result.scenario_object``).

    Returns
    -------
    Path
        The file written.
    """
    scenario = _scenario_of(result, scenario)
    path = Path(path)
    write_atomically(path, report_html(result, scenario))
    return path


def _scenario_of(result, scenario):
    scenario = scenario if scenario is not None else getattr(result, "scenario_object", None)
    if scenario is None:
        raise DrakeRelaxError("report: the result does not keep its scenario; pass "
                              "write_report(result, path, scenario=...)")
    if len(scenario.volumes) != len(result.via_points):
        raise DrakeRelaxError(f"report: the scenario has {len(scenario.volumes)} via-volumes "
                              f"but the result {len(result.via_points)} via-points")
    return scenario


def report_html(result, scenario):
    """The report page as a string (see :func:`write_report`)."""
    started = time.perf_counter()
    scene = scene_html(result, scenario)
    plots = plot_images(result, scenario)
    elapsed = time.perf_counter() - started
    return _page(result, scenario, scene, plots, elapsed)


_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0 auto;
       max-width: 1200px; padding: 0 1.2em 3em; color: #222; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { margin-top: 1.6em; }
.meta { color: #666; font-size: 0.9em; }
table { border-collapse: collapse; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.outside td { background: #fdd; }
.ok { color: #070; font-weight: bold; } .bad { color: #b00; font-weight: bold; }
#scene-frame { width: 100%; height: 640px; border: 1px solid #bbb; }
.legend span.swatch { display: inline-block; width: 1.6em; height: 0.8em;
                      margin: 0 0.3em 0 1em; vertical-align: middle; border: 1px solid #888; }
figure { margin: 1.2em 0; } figure img { max-width: 100%; }
figcaption { color: #444; font-size: 0.9em; }
body.scene-only { max-width: none; padding: 0; margin: 0; overflow: hidden; }
body.scene-only > *:not(#scene), body.scene-only #scene > *:not(#scene-frame) { display: none; }
body.scene-only #scene-frame { position: fixed; inset: 0; width: 100vw; height: 100vh;
                               border: 0; }
"""

# Marks the page once every plot image has decoded (checked by the browser test):
# body[data-images] = "decoded/total", body[data-images-ok] = "true" or "false".
# "#scene-only" shows the 3D view alone, filling the window.
_SCRIPT = """
(function () {
  function layout() {
    document.body.classList.toggle("scene-only", location.hash === "#scene-only");
  }
  window.addEventListener("hashchange", layout);
  layout();
  var images = Array.prototype.slice.call(document.querySelectorAll("img"));
  Promise.all(images.map(function (img) {
    return img.decode().then(function () { return img.naturalWidth > 0; },
                             function () { return false; });
  })).then(function (ok) {
    var decoded = ok.filter(Boolean).length;
    document.body.setAttribute("data-images", decoded + "/" + images.length);
    document.body.setAttribute("data-images-ok", String(decoded === images.length));
  });
})();
"""


def _page(result, scenario, scene, plots, elapsed_s):
    import drakerelax
    title = f"drakerelax report — {result.scenario}"
    legend = "".join(
        f'<span class="swatch" style="background:{_css_colour(colour)}"></span>{html.escape(text)}'
        for colour, text in [
            ((1.0, 0.4, 0.0, 1.0), "robot, optimised trajectory"),
            ((1.0, 0.4, 0.0, GHOST_OPACITY), "ghost robot, initial trajectory"),
            (_COLOURS["volume"], "via-volumes (truncated-cone shells)"),
            (_COLOURS["ball"], "pose balls"),
            (_COLOURS["axis_cone"], "approach-axis cones"),
            (_COLOURS["nominal_path"], "nominal (initial) tool path"),
            (_COLOURS["optimised_path"], "optimised tool path"),
            (_COLOURS["target"], "isocenter / targets"),
        ])
    figures = "\n".join(
        f'<figure id="plot-{key}"><img alt="{html.escape(caption)}" '
        f'src="data:image/png;base64,{data}"><figcaption>{html.escape(caption)}'
        f"</figcaption></figure>" for key, caption, data in plots)
    drake_version = _package_version("drake")
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)}</title>
<style>{_CSS}</style>
</head>
<body>
<header>
<h1>{html.escape(title)}</h1>
<p class="meta">drakerelax {html.escape(drakerelax.__version__)}, Drake
{html.escape(str(drake_version))}; generated {time.strftime("%Y-%m-%d %H:%M:%S")} in
{elapsed_s:.1f} s from the saved result (the optimisation is not re-run).</p>
</header>
<section id="summary">
<h2>Summary</h2>
{_summary_table(result, scenario)}
{_violations_html(result)}
</section>
<section id="scene">
<h2>3D scene</h2>
<p class="legend">{legend}</p>
<p class="meta">Drag to orbit, scroll to zoom. The animation loops at real time
(T = {result.duration_s:g} s); the controls (top right of the view, "Animations") pause
and scrub it, and the scene tree hides items (<code>drake/robot/initial</code> is the
ghost). <a href="#scene-only">Full-window view</a> (<a href="#">back</a>).</p>
<iframe id="scene-frame" title="Meshcat scene of the robot, via-volumes and tool paths"
 srcdoc="{html.escape(scene, quote=True)}"></iframe>
</section>
<section id="plots">
<h2>Plots</h2>
{figures}
</section>
<section id="via-points">
<h2>Via-points</h2>
<p class="meta">Deviation of each optimised via-point from its volume's nominal pose:
tool-point distance and the angle between the approach axes (re-derived by forward
kinematics).</p>
{_via_point_table(result, scenario)}
</section>
<script>{_SCRIPT}</script>
</body>
</html>
"""


def _package_version(name):
    from importlib import metadata
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "?"


def _css_colour(rgba):
    r, g, b, a = rgba
    return f"rgba({round(255 * r)}, {round(255 * g)}, {round(255 * b)}, {a:g})"


def _summary_rows(result, scenario):
    robot = scenario.robot
    kinds = {}
    for volume in scenario.volumes:
        kinds[volume.kind] = kinds.get(volume.kind, 0) + 1
    law = (f"{result.initial_motion_law.describe()} → {result.motion_law.describe()} "
           "(optimised)" if result.motion_law_history and result.initial_motion_law
           else result.motion_law.describe() if result.motion_law else "")
    rows = [
        ("scenario", result.scenario),
        ("robot", f"{robot.model} (tool frame {robot.tool_frame.name()}, "
                  f"{robot.num_positions} joints)"),
        ("path", f"{len(scenario.volumes)} via-volumes: "
                 + ", ".join(f"{n} × {k}" for k, n in kinds.items())),
        ("motion law", law),
        ("duration", f"{result.duration_s:g} s at {result.sample_rate_hz:g} Hz"),
        ("cost", f"{result.cost_name} ({result.units})"),
        ("cost before", f"{result.initial_cost:.4g} {result.units}"),
        ("cost after", f"{result.cost:.4g} {result.units}"),
        ("reduction", f"{result.reduction:.2f}× "
                      f"({100 * (1 - result.cost / result.initial_cost):.1f} % lower)"
         if result.initial_cost > 0 else "–"),
        ("sweeps", f"{result.iterations} (stopped by {result.stopped_by})"),
        ("evaluations", f"{result.evaluations} ({result.ik_solves} IK solves)"),
        ("wall time", f"{result.wall_time_s:.1f} s"),
    ]
    if result.motion_law_history:
        rows.append(("motion-law search", f"{result.motion_law_history[0]:.4g} → "
                                          f"{result.motion_law_history[-1]:.4g} {result.units} "
                                          f"in {len(result.motion_law_history) - 1} sweeps"))
    initial = result.initial_feasibility
    rows.append(("feasible", _feasible_html(result.feasibility)
                 + (f" (initial path: {_feasible_html(initial)})" if initial is not None
                    else "")))
    margin = _envelope_text(result)
    if margin:
        rows.append(("envelope margin", margin))
    inside = sum(bool(p.inside) for p in result.via_points)
    rows.append(("via-points inside their volumes",
                 f"{inside} of {len(result.via_points)}"))
    return rows


def _envelope_text(result):
    """The law's margin in the toppra speed envelope (1.0: it touches a limit), when the
    result has one (``result.envelope``, or a bare ``result.envelope_margin``)."""
    envelope = getattr(result, "envelope", None)
    margin = getattr(envelope, "margin", getattr(result, "envelope_margin", None))
    if margin is None:
        return ""
    text = (f"{float(margin):.3f}" if isinstance(margin, (int, float, np.floating))
            else str(margin))
    minimum = getattr(envelope, "min_duration_s", None)
    if minimum is not None:
        text += (f" (1.0 touches a limit; the path could be traversed in "
                 f"{float(minimum):.3g} s at the fastest)")
    return html.escape(text)


def _feasible_html(feasibility):
    if feasibility.ok:
        return '<span class="ok">yes</span>'
    return (f'<span class="bad">no</span>, {len(feasibility.violations)} '
            f'violation{"s" if len(feasibility.violations) != 1 else ""}')


_RAW_HTML_KEYS = {"feasible", "envelope margin"}


def _summary_table(result, scenario):
    cells = "\n".join(
        f'<tr><th>{html.escape(key)}</th><td data-key="{html.escape(key)}">'
        f'{value if key in _RAW_HTML_KEYS else html.escape(str(value))}</td></tr>'
        for key, value in _summary_rows(result, scenario))
    return f'<table class="summary">\n{cells}\n</table>'


def _violations_html(result):
    violations = result.feasibility.violations
    if not violations:
        return ""
    items = "".join(f"<li>{html.escape(str(v))}</li>" for v in violations[:50])
    more = f"<li>… {len(violations) - 50} more</li>" if len(violations) > 50 else ""
    return f"<h3>Limit violations</h3><ul>{items}{more}</ul>"


def _via_point_table(result, scenario):
    rows = []
    for point, volume in zip(result.via_points, scenario.volumes):
        rows.append(
            f'<tr class="{"inside" if point.inside else "outside"}" '
            f'data-index="{point.index}" data-deviation-m="{point.deviation_m!r}" '
            f'data-deviation-rad="{point.deviation_rad!r}">'
            f'<td class="num">{point.index}</td><td>{html.escape(volume.describe())}</td>'
            f'<td class="num">{point.time:.3f}</td>'
            f'<td class="num deviation-mm">{1e3 * point.deviation_m:.2f}</td>'
            f'<td class="num deviation-deg">{math.degrees(point.deviation_rad):.3f}</td>'
            f'<td>{"yes" if point.inside else "NO"}</td></tr>')
    return ('<table class="via-points">\n<tr><th>#</th><th>volume</th><th>time (s)</th>'
            '<th>deviation (mm)</th><th>approach-axis deviation (°)</th><th>inside</th></tr>\n'
            + "\n".join(rows) + "\n</table>")


# --- the 3D scene -------------------------------------------------------------------------
def _new_meshcat():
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
    try:
        return _offline(_build_scene(result, scenario))
    finally:
        # The diagram, the visualizer and the contexts form reference cycles that keep
        # the Meshcat object, its server thread and its port alive; collect them now.
        gc.collect()


def _build_scene(result, scenario):
    meshcat = _new_meshcat()
    _animate_robots(meshcat, result, scenario)
    scale = _scene_scale(result, scenario)
    _draw_volumes(meshcat, scenario.volumes, scale)
    _draw_paths(meshcat, result, scenario, scale)
    _set_camera(meshcat, result, scenario)
    return meshcat.StaticHtml()


#: Absolute URLs in the exported document. Only three.js/meshcat code references any:
#: the WebXR help page and the WebXR controller-model CDN (used only in a VR session),
#: and two comments. The XHTML namespace is an identifier, never fetched.
_URL = re.compile(r"https?://(?!www\.w3\.org/)[^\s\"'`<>()]*")


def _offline(document):
    """The exported scene with every external URL neutralised, so the file never
    reaches out of the machine, even from a code path that a report does not use."""
    return _URL.sub("#", document)


def _robot_plant(builder, scenario, prefixes):
    """A plant with a SceneGraph holding one copy of the scenario's robot per prefix,
    each welded like the scenario's robot; returns (plant, scene_graph, instances)."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    robot = scenario.robot
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    base_name, X_WB = robot.base_frame_name, robot.X_WB
    instances = []
    for prefix in prefixes:
        parser = Parser(plant, prefix)
        parser.package_map().Add(PACKAGE_NAME, str(models_dir()))
        if robot.model.startswith("package://"):
            added = parser.AddModels(url=robot.model)
        else:
            added = parser.AddModels(file_name=robot.model)
        base = next(plant.GetFrameByName(base_name, i) for i in added
                    if plant.HasFrameNamed(base_name, i))
        plant.WeldFrames(plant.world_frame(), base, X_WB)
        instances.append(added)
    plant.Finalize()
    return plant, scene_graph, instances


def _animate_robots(meshcat, result, scenario):
    """Record the optimised trajectory and, on the ghost, the initial one."""
    from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role
    from pydrake.systems.framework import DiagramBuilder
    trajectories = [("optimised", result.trajectory)]
    if result.initial_trajectory is not None:
        trajectories.append(("initial", result.initial_trajectory))
    builder = DiagramBuilder()
    plant, scene_graph, instances = _robot_plant(builder, scenario,
                                                 [name for name, _ in trajectories])
    params = MeshcatVisualizerParams()
    params.role = Role.kIllustration
    params.prefix = "robot"
    params.publish_period = 1.0 / ANIMATION_FPS
    visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    # Each robot copy is one model instance with all its joints (a URDF is one).
    times = np.arange(int(math.floor(result.duration_s * ANIMATION_FPS + 1e-9)) + 1) \
        / ANIMATION_FPS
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
    return Rgba(*_COLOURS[key])


def _draw_volumes(meshcat, volumes, scale):
    from pydrake.geometry import Sphere
    from pydrake.math import RigidTransform
    targets = []
    for i, volume in enumerate(volumes):
        path = f"/volumes/{i:03d}_{volume.kind}"
        if isinstance(volume, TruncatedCone):
            vertices, faces = shell_sector_mesh(volume.apex, volume.direction, volume.radius,
                                                volume.distance_tolerance,
                                                volume.angle_tolerance)
            meshcat.SetTriangleMesh(path, vertices.T, faces.T, _rgba("volume"))
            targets.append(volume.apex)
        elif isinstance(volume, PoseBall):
            if volume.radius > 0:
                meshcat.SetObject(path + "/ball", Sphere(volume.radius), _rgba("ball"))
                meshcat.SetTransform(path + "/ball", RigidTransform(volume.position))
            _draw_axis_cone(meshcat, path + "/axes", volume.position, volume.R0[:, 2],
                            volume.axis_tolerance, 0.5 * scale)
        elif isinstance(volume, FixedPose):
            _draw_axis_cone(meshcat, path + "/axes", volume.position,
                            volume.R0.matrix()[:, 2], 0.0, 0.5 * scale)
        else:  # a type this report does not know yet: its nominal pose as a glyph
            X = volume.nominal_pose
            _draw_axis_cone(meshcat, path + "/axes", X.translation(),
                            X.rotation().matrix()[:, 2], 0.0, 0.5 * scale)
    for k, p in enumerate(_unique_points(targets)):
        meshcat.SetObject(f"/targets/{k}", Sphere(0.02), _rgba("target"))
        meshcat.SetTransform(f"/targets/{k}", RigidTransform(p))


def _unique_points(points, tol=1e-9):
    unique = []
    for p in points:
        if not any(np.linalg.norm(p - q) <= tol for q in unique):
            unique.append(np.asarray(p, float))
    return unique


def _draw_axis_cone(meshcat, path, p, axis, half_angle, length):
    """The cone of admitted approach axes as a small glyph at p; a line when α = 0."""
    from pydrake.geometry import Rgba
    axis = axis / np.linalg.norm(axis)
    tip = p + length * axis
    meshcat.SetLine(path + "/axis", np.column_stack([p, tip]), 2.0, Rgba(0.9, 0.6, 0.0, 1.0))
    if half_angle > 0:
        vertices, faces = cone_mesh(p, axis, half_angle, length)
        meshcat.SetTriangleMesh(path + "/cone", vertices.T, faces.T, _rgba("axis_cone"))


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
        meshcat.SetTriangleMesh(f"/paths/{name}/tube", vertices.T, faces.T,
                                _rgba(f"{name}_path"))
        for point in points or []:
            key = f"/paths/{name}_via_points/{point.index:03d}"
            meshcat.SetObject(key, Sphere(0.12 * scale), _rgba(f"{name}_point"))
            meshcat.SetTransform(key, RigidTransform(np.asarray(point.position, float)))


def _set_camera(meshcat, result, scenario):
    """Look at the whole workcell: every body origin over the motion and the tool path."""
    robot = scenario.robot
    t = np.linspace(0.0, result.duration_s, 7)
    points = [robot.tool_positions(result.trajectory.positions(
        np.linspace(0.0, result.duration_s, 50)))]
    context = robot.plant.CreateDefaultContext()
    bodies = [robot.plant.get_body(index) for index in robot.plant.GetBodyIndices(
        robot.tool_frame.body().model_instance())]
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


# --- meshes ---------------------------------------------------------------------------------
def _basis(direction):
    """Two unit vectors completing ``direction`` to a right-handed orthonormal basis."""
    d = direction / np.linalg.norm(direction)
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(d, helper)
    e1 /= np.linalg.norm(e1)
    return d, e1, np.cross(d, e1)


def shell_sector_mesh(apex, direction, radius, distance_tolerance, angle_tolerance,
                      rings=6, segments=36):
    """Closed triangle mesh of a truncated-cone via-volume.

    The set of points a + r·d with r0 − δ ≤ r ≤ r0 + δ and ∠(d, direction) ≤ α: two
    spherical caps joined by the conical band at angle α.

    Returns
    -------
    vertices : ndarray, shape (N, 3)
    faces : ndarray of int32, shape (M, 3)
    """
    d, e1, e2 = _basis(np.asarray(direction, float))
    apex = np.asarray(apex, float)
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    theta = np.linspace(0.0, angle_tolerance, rings + 1)[1:]
    vertices, faces = [], []

    def cap(r, outward):
        start = len(vertices)
        vertices.append(apex + r * d)
        for th in theta:
            for ph in phi:
                u = math.cos(th) * d + math.sin(th) * (math.cos(ph) * e1 + math.sin(ph) * e2)
                vertices.append(apex + r * u)

        def ring(k, j):
            return start + 1 + k * segments + j % segments
        triangles = [(start, ring(0, j), ring(0, j + 1)) for j in range(segments)]
        for k in range(rings - 1):
            for j in range(segments):
                a, b, c, e = ring(k, j), ring(k, j + 1), ring(k + 1, j), ring(k + 1, j + 1)
                triangles.extend([(a, c, b), (b, c, e)])
        faces.extend(triangles if outward else [(a, c, b) for a, b, c in triangles])
        return lambda j: ring(rings - 1, j)

    outer = cap(radius + distance_tolerance, True)
    inner = cap(radius - distance_tolerance, False)
    for j in range(segments):  # the conical band between the caps' rims
        faces.extend([(outer(j), inner(j), outer(j + 1)), (outer(j + 1), inner(j),
                                                          inner(j + 1))])
    return np.array(vertices, float), np.array(faces, np.int32)


def tube_mesh(points, radius, segments=8):
    """Triangle mesh of a thin open tube along a polyline ``points`` (N, 3)."""
    points = np.asarray(points, float)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-9])
    points = points[keep]
    tangents = np.gradient(points, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    _, normal, _ = _basis(tangents[0])
    rings = []
    for p, t in zip(points, tangents):
        normal = normal - np.dot(normal, t) * t  # carried along, so the tube never twists
        normal /= np.linalg.norm(normal)
        binormal = np.cross(t, normal)
        rings.append(p + radius * (np.cos(phi)[:, None] * normal + np.sin(phi)[:, None]
                                   * binormal))
    vertices = np.vstack(rings)
    faces = []
    for k in range(len(points) - 1):
        for j in range(segments):
            a, b = k * segments + j, k * segments + (j + 1) % segments
            faces.extend([(a, b, a + segments), (b, b + segments, a + segments)])
    return vertices, np.array(faces, np.int32).reshape(-1, 3)


def cone_mesh(tip, axis, half_angle, length, segments=24):
    """Triangle mesh of a closed cone with its tip at ``tip`` opening along ``axis``."""
    d, e1, e2 = _basis(np.asarray(axis, float))
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    radius = length * math.tan(half_angle)
    centre = np.asarray(tip, float) + length * d
    rim = [centre + radius * (math.cos(ph) * e1 + math.sin(ph) * e2) for ph in phi]
    vertices = np.array([tip, centre] + rim, float)
    faces = []
    for j in range(segments):
        a, b = 2 + j, 2 + (j + 1) % segments
        faces.extend([(0, b, a), (1, a, b)])
    return vertices, np.array(faces, np.int32)


# --- the plots ------------------------------------------------------------------------------
def plot_images(result, scenario):
    """The report's plots as ``(key, caption, base64 PNG)`` triples."""
    return [(key, caption, _png(figure)) for key, caption, figure in _plots(result, scenario)]


def figures(result, scenario=None):
    """The report's plots as matplotlib figures, by key ("cost", "motion-law", "jerk",
    "limits"), e.g. to show them in a notebook."""
    return {key: figure for key, _, figure in _plots(result, _scenario_of(result, scenario))}


def scene_iframe(result, scenario=None, height=600):
    """The Meshcat scene as an ``<iframe srcdoc>`` HTML snippet (for a notebook cell)."""
    scene = scene_html(result, _scenario_of(result, scenario))
    # In a <div>: IPython warns about bare <iframe> HTML (it suggests its IFrame, which
    # needs a URL; this scene has none, it is the document itself).
    return (f'<div><iframe style="width: 100%; height: {int(height)}px; border: 0" '
            f'srcdoc="{html.escape(scene, quote=True)}"></iframe></div>')


def _plots(result, scenario):
    samples = result.trajectory.sample(result.sample_rate_hz)
    initial = (result.initial_trajectory.sample(result.sample_rate_hz)
               if result.initial_trajectory is not None else None)
    return [
        ("cost", "Cost after each sweep of the rubber band (cf. the paper's Fig. 6)"
                 + ("; right: the motion-law search on the initial path (case B)"
                    if result.motion_law_history else ""), _cost_figure(result)),
        ("motion-law", "Motion law: normalised arc length s(t) and velocity profile ṡ(t) "
                       "(cf. the paper's Fig. 5)"
                       + ("; before and after its optimisation" if _law_changed(result)
                          else ""), _motion_law_figure(result)),
        ("jerk", "Joint jerk over time, initial and optimised trajectory",
         _jerk_figure(result, samples, initial)),
        ("limits", "Joint velocity and acceleration as a fraction of their limits",
         _limits_figure(result, scenario, samples, initial)),
    ]


def _figure(width, height):
    from matplotlib.figure import Figure
    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def _png(figure):
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=100)
    return base64.b64encode(buffer.getvalue()).decode("ascii")


def _law_changed(result):
    return (result.initial_motion_law is not None and result.motion_law is not None
            and result.initial_motion_law is not result.motion_law)


def _cost_figure(result):
    figure = _figure(10, 3.6)
    axes = figure.subplots(1, 2 if result.motion_law_history else 1, squeeze=False)[0]
    sweeps = np.arange(len(result.history))
    axes[0].plot(sweeps, result.history, "o-", color="tab:green")
    axes[0].set(xlabel="sweep", ylabel=f"{result.cost_name} ({result.units})",
                title=f"relaxed path: {result.initial_cost:.4g} → {result.cost:.4g}")
    axes[0].set_ylim(0, 1.08 * max(result.history))
    axes[0].grid(alpha=0.3)
    if result.motion_law_history:
        history = result.motion_law_history
        axes[1].plot(np.arange(len(history)), history, "o-", color="tab:purple",
                     markersize=3)
        axes[1].set(xlabel="sweep", ylabel=f"{result.cost_name} ({result.units})",
                    title=f"motion-law search: {history[0]:.4g} → {history[-1]:.4g}")
        axes[1].set_ylim(0, 1.08 * max(history))
        axes[1].grid(alpha=0.3)
    return figure


def _motion_law_figure(result):
    figure = _figure(10, 3.6)
    ax_s, ax_v = figure.subplots(1, 2)
    t = np.linspace(0.0, result.duration_s, 801)
    laws = [("optimised law" if _law_changed(result) else "law", result.motion_law,
             "tab:blue", "-")]
    if _law_changed(result):
        laws.insert(0, ("initial law", result.initial_motion_law, "tab:gray", "--"))
    for label, law, colour, style in laws:
        s, sd = law.evaluate(t)[:2]
        ax_s.plot(t, s, style, color=colour, label=f"{label}: {law.describe()}")
        ax_v.plot(t, sd, style, color=colour, label=label)
        values = getattr(law, "values", None)
        if values is not None:
            ax_s.plot(law.times, values, "o", color=colour, markersize=3)
    ax_s.set(xlabel="t (s)", ylabel="s (normalised arc length)", title="s(t)")
    ax_v.set(xlabel="t (s)", ylabel="ṡ (1/s)", title="velocity profile ṡ(t)")
    length = getattr(result.trajectory, "path_length", None)
    if length:
        ax_v.secondary_yaxis("right", functions=(lambda x: x * length,
                                                 lambda y: y / length)).set_ylabel(
            f"tool speed (m/s), path {length:.3f} m")
    for axes in (ax_s, ax_v):
        axes.grid(alpha=0.3)
    ax_s.legend(fontsize=8, loc="upper left")
    return figure


def _jerk_figure(result, samples, initial):
    n = samples.q.shape[1]
    columns = min(3, n)
    rows = math.ceil(n / columns)
    figure = _figure(10, 2.3 * rows + 0.6)
    axes = np.atleast_1d(figure.subplots(rows, columns, sharex=True, squeeze=False)).ravel()
    for j in range(n):
        ax = axes[j]
        if initial is not None:
            ax.plot(initial.t, initial.qddd[:, j], color="tab:gray", lw=0.9,
                    label="initial")
        ax.plot(samples.t, samples.qddd[:, j], color="tab:red", lw=0.9, label="optimised")
        ax.set_title(samples.joint_names[j], fontsize=9)
        ax.grid(alpha=0.3)
        if j % columns == 0:
            ax.set_ylabel("jerk (rad/s³)")
        if j >= n - columns:
            ax.set_xlabel("t (s)")
    for ax in axes[n:]:
        ax.set_visible(False)
    axes[0].legend(fontsize=8)
    before = np.max(np.abs(initial.qddd)) if initial is not None else math.nan
    after = np.max(np.abs(samples.qddd))
    figure.suptitle(f"max |q⃛|: initial {before:.4g} → optimised {after:.4g} rad/s³")
    return figure


def _limits_figure(result, scenario, samples, initial):
    robot = scenario.robot
    figure = _figure(10, 6)
    axes = figure.subplots(2, 1, sharex=True)
    colours = [f"C{j}" for j in range(samples.q.shape[1])]
    for ax, kind, attribute, limits in (
            (axes[0], "velocity", "qd", robot.velocity_limits),
            (axes[1], "acceleration", "qdd", robot.acceleration_limits)):
        limits = np.asarray(limits, float)
        known = np.isfinite(limits) & (limits > 0)
        scale = np.where(known, limits, 1.0)
        worst = 0.0
        for j, name in enumerate(samples.joint_names):
            if not known[j]:
                continue
            ratio = np.abs(getattr(samples, attribute)[:, j]) / scale[j]
            worst = max(worst, float(ratio.max()))
            ax.plot(samples.t, ratio, color=colours[j], lw=1.1, label=name)
            if initial is not None:
                ax.plot(initial.t, np.abs(getattr(initial, attribute)[:, j]) / scale[j],
                        color=colours[j], lw=0.7, ls=":", alpha=0.7)
        ax.axhline(1.0, color="black", lw=1.2, ls="--")
        ax.text(0.0, 1.0, " limit", va="bottom", fontsize=8)
        ax.set_ylabel(f"|{kind}| / limit")
        missing = [n for n, k in zip(samples.joint_names, known) if not k]
        note = f"; no limit for {', '.join(missing)}" if missing else ""
        ax.set_title(f"{kind}: optimised (solid), initial (dotted); "
                     f"peak {100 * worst:.0f} % of its limit{note}", fontsize=10)
        ax.set_ylim(0.0, max(1.1, 1.05 * worst))
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, ncol=min(6, samples.q.shape[1]), loc="upper right")
    axes[1].set_xlabel("t (s)")
    return figure


# --- feasibility plots (notebooks) ---------------------------------------------------------
def phase_plane_figure(envelope, motion_laws):
    """The phase plane of a path: toppra's maximal path velocity ṡ*(σ) and the path
    velocity ṡ(σ) of each motion law in ``motion_laws`` (a dict label → law).

    Parameters
    ----------
    envelope : drakerelax.envelope.SpeedEnvelope
    """
    figure = _figure(9, 4)
    axes = figure.subplots()
    sigma = envelope.gridpoints
    axes.fill_between(sigma, envelope.sd_max, color="tab:green", alpha=0.15,
                      label="admissible (below ṡ*)")
    axes.plot(sigma, envelope.sd_max, color="tab:green",
              label=f"ṡ*(σ), time-optimal: {envelope.min_duration_s:.2f} s")
    for label, law in motion_laws.items():
        t = law.time_at(sigma)
        axes.plot(sigma, law.evaluate(t)[1], label=f"{label} (T = {law.duration:g} s)")
    axes.set(xlabel="normalised arc length σ", ylabel="path velocity ṡ (1/s)",
             title="phase plane of the path")
    axes.set_ylim(0, 1.1 * max(float(np.max(envelope.sd_max)), 1e-9))
    axes.grid(alpha=0.3)
    axes.legend(loc="upper right", fontsize=8)
    return figure


def program_figure(samples, velocity_limits, acceleration_limits):
    """Joint positions and |q̇|, |q̈| against the limits of a sampled robot program
    (:class:`drakerelax.approach.ProgramSamples`), its segments shaded."""
    figure = _figure(10, 7)
    axes = figure.subplots(3, 1, sharex=True)
    t = samples.t
    names = np.asarray(samples.segment)
    shades = {"approach": "tab:blue", "retract": "tab:orange"}
    for ax in axes:
        for name, colour in shades.items():
            inside = names == name
            if np.any(inside):
                ax.axvspan(t[inside][0], t[inside][-1], color=colour, alpha=0.08)
        ax.grid(alpha=0.3)
    for j, joint in enumerate(samples.joint_names):
        axes[0].plot(t, samples.q[:, j], label=joint)
        axes[1].plot(t, np.abs(samples.qd[:, j]) / velocity_limits[j])
        axes[2].plot(t, np.abs(samples.qdd[:, j]) / acceleration_limits[j])
    for ax in axes[1:]:
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle="--")
    axes[0].set(ylabel="q (rad)", title="approach (blue) · motion · retract (orange)")
    axes[0].legend(fontsize=7, ncol=6, loc="upper right")
    axes[1].set(ylabel="|q̇| / limit")
    axes[2].set(ylabel="|q̈| / limit", xlabel="t (s)")
    return figure
