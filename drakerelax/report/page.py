"""The HTML report of a result: one self-contained page with the Meshcat scene, the
plots and a summary.

:func:`write_report` writes one file that opens offline: no CDN, no server, no external
URL. It reads a :class:`~drakerelax.search.results.Result` and its scenario and never re-runs
the optimisation; it only recomputes forward kinematics to draw the tool paths.
"""

import html
import math
import time
from pathlib import Path

import numpy as np

from drakerelax.io import write_atomically
from drakerelax.report.plots import plot_images
from drakerelax.report.scene import COLOURS, GHOST_OPACITY, scene_and_roles
from drakerelax.report.source import scenario_of
from drakerelax.robot.obstacles import OBSTACLE_RGBA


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
    scenario = scenario_of(result, scenario)
    path = Path(path)
    write_atomically(path, report_html(result, scenario))
    return path


def report_html(result, scenario):
    """The report page as a string (see :func:`write_report`)."""
    started = time.perf_counter()
    scene, roles = scene_and_roles(result, scenario)
    plots = plot_images(result, scenario)
    elapsed = time.perf_counter() - started
    return _page(result, scenario, scene, roles, plots, elapsed)


_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0 auto;
       max-width: 1200px; padding: 0 1.2em 3em; color: #222; }
h1 { font-size: 1.4em; margin: 0.5em 0 0.1em; } h2 { margin-top: 1.6em; }
.meta { color: #666; font-size: 0.9em; } header .meta { margin: 0.2em 0; }
.headline { font-size: 1.05em; margin: 0.2em 0; }
.legend { margin: 0.4em 0; line-height: 1.6; } .legend .entry { white-space: nowrap; }
table { border-collapse: collapse; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.outside td { background: #fdd; }
.ok { color: #070; font-weight: bold; } .bad { color: #b00; font-weight: bold; }
#scene-frame { width: 100%; height: 660px; border: 1px solid #bbb; }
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
# body[data-images] = "decoded/total", body[data-images-ok] = "true" or "false";
# body[data-scene-box] = "left,top,width,height" of the 3D view at load.
# "#scene-only" shows the 3D view alone, filling the window.
_SCRIPT = """
(function () {
  function layout() {
    document.body.classList.toggle("scene-only", location.hash === "#scene-only");
  }
  window.addEventListener("hashchange", layout);
  layout();
  // Where the 3D view lies in the window (CSS px), for the browser test of the first screen.
  var frame = document.getElementById("scene-frame").getBoundingClientRect();
  document.body.setAttribute("data-scene-box", [frame.left, frame.top, frame.width,
                                                 frame.height].map(Math.round).join(","));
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


def _page(result, scenario, scene, roles, plots, elapsed_s):
    title = f"drakerelax report — {result.scenario.name}"
    legend = " ".join(
        f'<span class="entry"><span class="swatch" style="background:{_css_colour(colour)}">'
        f"</span>{html.escape(text)}</span>"
        for colour, text in _legend(
            roles,
            result.initial_trajectory is not None,
            scenario.robot.obstacles,
            scenario.volumes,
        )
    )
    figures = "\n".join(
        f'<figure id="plot-{key}"><img alt="{html.escape(caption)}" '
        f'src="data:image/png;base64,{data}"><figcaption>{html.escape(caption)}'
        f"</figcaption></figure>"
        for key, caption, data in plots
    )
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
<p class="headline">{html.escape(_headline(result))}</p>
<p class="meta">drakerelax {html.escape(_package_version("drakerelax"))}, Drake
{html.escape(str(drake_version))}; generated {time.strftime("%Y-%m-%d %H:%M:%S")} in
{elapsed_s:.1f} s from the saved result (the optimisation is not re-run).</p>
</header>
<section id="scene">
<p class="legend">{legend}</p>
<iframe id="scene-frame" title="Meshcat scene of the robot, via-volumes and tool paths"
 srcdoc="{html.escape(scene, quote=True)}"></iframe>
<p class="meta">3D scene: drag to orbit, scroll to zoom. The animation loops at real time
(T = {result.duration_s:g} s); the controls (top right of the view, "Animations") pause
and scrub it, and the scene tree hides items (<code>drake/robot/initial</code> is the
ghost). <a href="#scene-only">Full-window view</a> (<a href="#">back</a>).</p>
</section>
<section id="summary">
<h2>Summary</h2>
{_summary_table(result, scenario)}
{_violations_html(result)}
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


#: Legend text of each volume-glyph colour role, in legend order ("target": see
#: :func:`_target_text`).
_ROLE_TEXT = {
    "volume": "truncated-cone shells (where the tool may be)",
    "ball": "pose balls (where the tool point may be)",
    "axis_cone": "approach-axis cones (how far the tool axis may tilt)",
    "target": "",
}


def _target_text(volumes):
    """What the red spheres are in this task: the apexes the cones' tools point at."""
    cones = [v for v in volumes if v.kind == "truncated_cone"]
    apexes = {tuple(np.round(np.asarray(v.apex, float), 9)) for v in cones}
    if len(cones) == 1:
        return "apex of the cone (the point the tool aims at)"
    if len(apexes) == 1:
        (p,) = apexes
        where = ", ".join(f"{x:.3g}" for x in p)
        return f"common apex of the {len(cones)} cones at ({where}) m (the point the tool aims at)"
    return f"apexes of the {len(cones)} cones ({len(apexes)} points the tool aims at)"


def _legend(roles, with_ghost, obstacles=(), volumes=()):
    """(colour, text) of what the scene holds: robots, the volume glyphs drawn, paths,
    obstacles, named as what they are in this task.

    The robots keep their model's own colours, so their swatch is a neutral grey."""
    entries = [((0.55, 0.55, 0.55, 1.0), "robot (model colours), optimised trajectory")]
    if obstacles:
        entries.append((OBSTACLE_RGBA, "obstacles: " + ", ".join(o.name for o in obstacles)))

    if with_ghost:
        entries.append(((0.55, 0.55, 0.55, GHOST_OPACITY), "ghost robot, initial trajectory"))
    entries += [
        (COLOURS[role], text or _target_text(volumes))
        for role, text in _ROLE_TEXT.items()
        if role in roles
    ]
    if with_ghost:
        entries.append((COLOURS["nominal_path"], "nominal (initial) tool path"))
    entries.append((COLOURS["optimised_path"], "optimised tool path"))
    return entries


def _headline(result):
    """The result in one line, for the top of the page."""
    verdict = "feasible" if result.feasible else "NOT feasible"
    return (
        f"{result.cost_name} {result.initial_cost:.4g} → {result.cost:.4g} {result.units} "
        f"({result.reduction:.2f}×, {result.method}), {verdict}; "
        f"{len(result.via_points)} via-points, T = {result.duration_s:g} s"
    )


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
    law = (
        f"{result.initial_motion_law.describe()} → {result.motion_law.describe()} (optimised)"
        if result.motion_law_history and result.initial_motion_law
        else result.motion_law.describe()
        if result.motion_law
        else ""
    )
    rows = [
        ("scenario", result.scenario.name),
        (
            "robot",
            f"{robot.model} (tool frame {robot.tool_frame.name()}, {robot.num_positions} joints)",
        ),
        (
            "path",
            f"{len(scenario.volumes)} via-volumes: "
            + ", ".join(f"{n} × {k}" for k, n in kinds.items()),
        ),
        ("motion law", law),
        ("duration", f"{result.duration_s:g} s at {result.sample_rate_hz:g} Hz"),
        ("cost", f"{result.cost_name} ({result.units})"),
        ("cost before", f"{result.initial_cost:.4g} {result.units}"),
        ("cost after", f"{result.cost:.4g} {result.units}"),
        (
            "reduction",
            f"{result.reduction:.2f}× ({100 * (1 - result.cost / result.initial_cost):.1f} % lower)"
            if result.initial_cost > 0
            else "–",
        ),
        ("iterations", f"{result.iterations} ({result.method}; stopped: {result.stopped_by})"),
        ("evaluations", f"{result.evaluations} ({result.ik_solves} IK solves)"),
        ("wall time", f"{result.wall_time_s:.1f} s"),
    ]
    if result.motion_law_history:
        rows.append(
            (
                "motion-law search",
                f"{result.motion_law_history[0]:.4g} → "
                f"{result.motion_law_history[-1]:.4g} {result.units} "
                f"in {len(result.motion_law_history) - 1} sweeps",
            )
        )
    initial = result.initial_feasibility
    rows.append(
        (
            "feasible",
            _feasible_html(result.feasibility)
            + (f" (initial path: {_feasible_html(initial)})" if initial is not None else ""),
        )
    )
    unchecked = list(getattr(result, "unchecked", None) or [])
    if unchecked:
        rows.append(
            (
                "not checked",
                f'<span class="bad">{html.escape(", ".join(unchecked))}</span>: '
                "no joint has such a limit, so <em>feasible</em> says nothing of "
                + ("it" if len(unchecked) == 1 else "them"),
            )
        )
    margin = _envelope_text(result)
    if margin:
        rows.append(("envelope margin", margin))
    inside = sum(bool(p.inside) for p in result.via_points)
    rows.append(("via-points inside their volumes", f"{inside} of {len(result.via_points)}"))
    c = getattr(result, "clearance", None)
    if c is not None:
        names = ", ".join(o.name for o in scenario.robot.obstacles) or "the model's own"
        rows.append(
            (
                "clearance",
                f"{1e3 * c.min_clearance_m:.1f} mm ({c.pair[0]} – {c.pair[1]} "
                f"at {c.time_s:.2f} s; margin {1e3 * c.margin:.0f} mm"
                f"{' (the robot against itself)' if c.is_self_pair else ''}; "
                f"obstacles: {names})",
            )
        )
    return rows


def _envelope_text(result):
    """The law's margin in the toppra speed envelope (1.0: it touches a limit), when the
    result has one (``result.envelope``, or a bare ``result.envelope_margin``)."""
    envelope = getattr(result, "envelope", None)
    margin = getattr(envelope, "margin", getattr(result, "envelope_margin", None))
    if margin is None:
        return ""
    text = f"{float(margin):.3f}" if isinstance(margin, (int, float, np.floating)) else str(margin)
    minimum = getattr(envelope, "min_duration_s", None)
    if minimum is not None:
        text += (
            f" (1.0 touches a limit; the path could be traversed in "
            f"{float(minimum):.3g} s at the fastest)"
        )
    return html.escape(text)


def _feasible_html(feasibility):
    if feasibility.ok:
        return '<span class="ok">yes</span>'
    return (
        f'<span class="bad">no</span>, {len(feasibility.violations)} '
        f"violation{'s' if len(feasibility.violations) != 1 else ''}"
    )


_RAW_HTML_KEYS = {"feasible", "envelope margin", "not checked"}


def _summary_table(result, scenario):
    cells = "\n".join(
        f'<tr><th>{html.escape(key)}</th><td data-key="{html.escape(key)}">'
        f"{value if key in _RAW_HTML_KEYS else html.escape(str(value))}</td></tr>"
        for key, value in _summary_rows(result, scenario)
    )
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
            f"<td>{'yes' if point.inside else 'NO'}</td></tr>"
        )
    return (
        '<table class="via-points">\n<tr><th>#</th><th>volume</th><th>time (s)</th>'
        "<th>deviation (mm)</th><th>approach-axis deviation (°)</th><th>inside</th></tr>\n"
        + "\n".join(rows)
        + "\n</table>"
    )
