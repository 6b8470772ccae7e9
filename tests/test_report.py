"""The HTML report: one offline file, the right numbers, no server left behind, and a
real browser (headless Chromium) that draws the 3D scene and decodes every plot."""

import gc
import html
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import threading
from html.parser import HTMLParser

import numpy as np
import pytest
from small_case import small_carm_yaml, strict_ur5e_yaml, third_difference_jerk

import drakerelax as dr
from drakerelax.errors import DrakeRelaxError


@pytest.fixture(scope="module")
def small_result(small):
    return dr.optimize(small, iterations=1)


def _os_threads():
    return len(os.listdir("/proc/self/task"))


def _listening_ports():
    """TCP ports this process listens on: the socket inodes among /proc/self/fd matched
    against the kernel's TCP tables, so other programs' servers on the machine don't count."""
    inodes = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:  # closed between the listing and the read
            continue
        if target.startswith("socket:["):
            inodes.add(target[len("socket:[") : -1])
    ports = set()
    for table in ("/proc/self/net/tcp", "/proc/self/net/tcp6"):
        try:
            lines = open(table).read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            if fields[3] == "0A" and fields[9] in inodes:  # TCP_LISTEN, and ours
                ports.add(int(fields[1].rsplit(":", 1)[1], 16))
    return ports


def test_listening_ports_sees_this_process_only():
    """The helper finds a socket this process opens, and nothing before it."""
    import socket

    before = _listening_ports()
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen()
        port = server.getsockname()[1]
        assert _listening_ports() - before == {port}
    assert port not in _listening_ports()


@pytest.fixture(scope="module")
def generated(small_result, tmp_path_factory):
    """The small case's report, with the thread counts and listening ports seen before
    and after it was written."""
    path = tmp_path_factory.mktemp("report") / "report.html"
    before = (threading.active_count(), _os_threads(), _listening_ports())
    written = dr.write_report(small_result, path)
    after = (threading.active_count(), _os_threads(), _listening_ports())
    return {
        "path": written,
        "text": written.read_text(encoding="utf-8"),
        "before": before,
        "after": after,
    }


class _Links(HTMLParser):
    """Every src/href in a document, and in the documents of its iframes' srcdoc."""

    def __init__(self):
        super().__init__()
        self.links, self.tags, self.images = [], [], 0

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        attrs = dict(attrs)
        if tag == "img":
            self.images += 1
        for key in ("src", "href"):
            if attrs.get(key) is not None:
                self.links.append((tag, key, attrs[key]))
        if tag == "iframe" and attrs.get("srcdoc"):
            inner = _Links()
            inner.feed(attrs["srcdoc"])
            self.links += inner.links
            self.tags += inner.tags


def _links(text):
    parser = _Links()
    parser.feed(text)
    return parser


# --- the file -------------------------------------------------------------------------------
def test_report_references_no_external_url(generated):
    parser = _links(generated["text"])
    assert "iframe" in parser.tags and "canvas" not in parser.tags  # the scene is embedded
    for tag, key, value in parser.links:
        assert value.startswith("data:") or value.startswith("#"), (tag, key, value[:80])
    # Nor anywhere in the inline code (the iframe's document unescaped): the only hosts
    # named are the XHTML namespace, an identifier that is never fetched, and the
    # page's own origin (Meshcat's websocket, which a static page never opens).
    code = html.unescape(generated["text"])
    hosts = set(re.findall(r"(?:https?|wss?|ftp)://([^/\s\"'<>`]+)", code))
    assert hosts <= {"www.w3.org", "${location.host}"}, hosts
    assert "//cdn." not in generated["text"]


def _summary_cell(text, key):
    match = re.search(rf'<td data-key="{re.escape(key)}">([^<]*)', text)
    assert match, key
    return match.group(1)


def test_report_shows_the_result(small, small_result, generated):
    text = generated["text"]
    # The costs shown are the trajectories' own max jerk, re-derived here by third
    # differences of sampled positions (2 % covers the difference quotient's smoothing).
    before = float(_summary_cell(text, "cost before").split()[0])
    after = float(_summary_cell(text, "cost after").split()[0])
    assert before == pytest.approx(
        third_difference_jerk(small_result.initial_trajectory, 250.0, 0.0), rel=0.02
    )
    assert after == pytest.approx(
        third_difference_jerk(small_result.trajectory, 250.0, 0.0), rel=0.02
    )
    assert float(_summary_cell(text, "reduction").split("×")[0]) == pytest.approx(
        before / after, abs=0.006
    )
    assert "envelope margin" in text
    # Each via-point row: inside by forward kinematics of the result's configuration, and
    # the deviation shown equals the FK distance from the volume's nominal position.
    rows = re.findall(
        r'<tr class="(inside|outside)" data-index="(\d+)".*?'
        r'<td class="num deviation-mm">([^<]+)</td>',
        text,
    )
    assert [int(i) for _, i, _ in rows] == list(range(len(small.volumes)))
    for (kind, index, shown_mm), point in zip(rows, small_result.via_points):
        volume = small.volumes[int(index)]
        X_WG = small.robot.tool_pose(point.q)
        assert kind == ("inside" if volume.contains(X_WG) else "outside")
        deviation = np.linalg.norm(X_WG.translation() - volume.nominal_pose.translation())
        assert float(shown_mm) == pytest.approx(1e3 * deviation, abs=0.006)
    # four plots, each a PNG data URI with a PNG signature
    images = re.findall(r'<img alt="[^"]*" src="data:image/png;base64,([^"]+)"', text)
    assert len(images) == 4
    import base64

    assert all(base64.b64decode(data)[:8] == b"\x89PNG\r\n\x1a\n" for data in images)


def test_report_leaves_no_server_or_thread_running(generated):
    threads, os_threads, ports = generated["before"]
    assert generated["after"][:2] == (threads, os_threads)
    assert generated["after"][2] <= ports, "a server is still listening"


def test_a_taken_port_does_not_matter(small_result, tmp_path):
    taken = []
    for port in (7000, 7001):  # Meshcat's own default range starts at 7000
        s = socket.socket()
        try:
            s.bind(("localhost", port))
            s.listen()
            taken.append(s)
        except OSError:
            s.close()  # already taken by someone else: fine, that is the point
    try:
        path = dr.write_report(small_result, tmp_path / "report.html")
    finally:
        for s in taken:
            s.close()
    assert path.stat().st_size > 100_000


def test_report_needs_the_scenario(small_result, tmp_path):
    import dataclasses

    bare = dataclasses.replace(small_result, scenario=None)
    with pytest.raises(DrakeRelaxError, match="scenario"):
        dr.write_report(bare, tmp_path / "report.html")


def test_strict_path_report_shows_zero_deviation(tmp_path):
    robot = dr.Robot("package://drakerelax/robots/ur5e.urdf", "tool0")
    text = strict_ur5e_yaml(robot, count=4, duration=2.0)
    scenario = dr.scenario_from_yaml(text)
    result = dr.optimize(scenario, iterations=1)
    page = dr.write_report(result, tmp_path / "report.html", scenario).read_text()
    rows = re.findall(
        r'<tr class="\w+" data-index="(\d+)" data-deviation-m="([^"]+)" '
        r'data-deviation-rad="([^"]+)">.*?<td class="num deviation-mm">([^<]+)'
        r'</td><td class="num deviation-deg">([^<]+)</td>',
        page,
    )
    assert len(rows) == len(scenario.volumes) == 4
    for _, metres, radians, shown_mm, shown_deg in rows:
        assert float(metres) <= 1e-5 and float(radians) <= 1e-4  # membership tolerances
        assert float(shown_mm) == 0.0 and float(shown_deg) == 0.0, (shown_mm, shown_deg)
    assert "fixed_pose" in page


def test_cone_glyph_is_the_volume(small):
    volume = small.volumes[2]
    (shell,) = [g for g in volume.glyphs(scale=0.1) if g.kind == "mesh"]
    vertices, faces = shell.points, shell.faces
    r = np.linalg.norm(vertices - volume.apex, axis=1)
    assert np.all(r >= volume.radius - volume.distance_tolerance - 1e-12)
    assert np.all(r <= volume.radius + volume.distance_tolerance + 1e-12)
    cos = (vertices - volume.apex) @ volume.direction / r
    assert np.all(np.arccos(np.clip(cos, -1, 1)) <= volume.angle_tolerance + 1e-12)
    # both caps and the rim are reached, and the surface is closed (every edge shared
    # by exactly two triangles)
    assert r.min() == pytest.approx(volume.radius - volume.distance_tolerance)
    assert r.max() == pytest.approx(volume.radius + volume.distance_tolerance)
    edges = {}
    for a, b, c in faces:
        for e in ((a, b), (b, c), (c, a)):
            key = tuple(sorted(e))
            edges[key] = edges.get(key, 0) + 1
    assert set(edges.values()) == {2}


# --- a real browser -----------------------------------------------------------------------
def _chromium():
    for name in (
        os.environ.get("DRAKERELAX_CHROMIUM"),
        "chromium",
        "chromium-browser",
        "google-chrome",
    ):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def _run_chromium(binary, url, *mode, attempts=3, timeout=240):
    """Headless Chromium on ``url``; a run that hangs (headless Chromium now and then
    never exits after --dump-dom or --screenshot, more often on a loaded machine) is
    killed with its whole process group and run again with a fresh profile. The
    timeout is a guard against a hang, not a measure of speed."""
    for attempt in range(attempts):
        try:
            return _chromium_once(binary, url, mode, timeout)
        except subprocess.TimeoutExpired:
            if attempt == attempts - 1:
                raise


def _chromium_once(binary, url, mode, timeout):
    with tempfile.TemporaryDirectory() as profile:
        command = [
            binary,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-gl=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--disable-component-update",
            "--no-first-run",
            f"--user-data-dir={profile}",
            "--window-size=1200,900",
            "--virtual-time-budget=2000",
            *mode,
            url,
        ]
        process = subprocess.Popen(
            command,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,  # its own group: the renderer and GPU processes too
        )
        try:
            stdout, stderr = process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.communicate()
            raise
        return subprocess.CompletedProcess(command, process.returncode, stdout, stderr)


@pytest.fixture(scope="module")
def chromium():
    binary = _chromium()
    if binary is None:
        reason = (
            "Chromium not found (Debian: apt-get install chromium; .ci/run installs "
            "it): the browser test of the report cannot run here"
        )
        print(reason)
        pytest.skip(reason)
    return binary


def test_browser_draws_the_scene_and_decodes_every_plot(chromium, generated, tmp_path):
    url = generated["path"].resolve().as_uri()
    # 1. the DOM after the page's own check of its images
    dom = _run_chromium(chromium, url, "--dump-dom")
    body = re.search(r"<body[^>]*>", dom.stdout)
    assert body, f"no DOM from Chromium: {dom.stderr[-2000:]}"
    images = _links(generated["text"]).images
    assert f'data-images="{images}/{images}"' in body.group(0), body.group(0)
    assert 'data-images-ok="true"' in body.group(0)
    # 2. the 3D view alone, filling the window: it must draw the (orange) robot, the
    # (blue) volumes and more, not only Meshcat's grey background and grid.
    shot = tmp_path / "scene.png"
    run = _run_chromium(chromium, url + "#scene-only", f"--screenshot={shot}")
    assert shot.is_file(), f"no screenshot: {run.stderr[-2000:]}"
    from matplotlib.image import imread

    pixels = imread(shot)[..., :3]
    assert pixels.shape[:2] == (900, 1200)
    saturation = pixels.max(axis=2) - pixels.min(axis=2)
    coloured = saturation > 0.25
    assert coloured.mean() > 0.01, f"only {100 * coloured.mean():.2f} % coloured pixels"
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    orange = coloured & (red > 0.5) & (red > green + 0.2) & (green > blue)
    assert orange.mean() > 0.005, "no robot in the view"
    assert (coloured & (blue > red + 0.15)).sum() > 50, "no via-volume in the view"


def test_first_screen_shows_the_scene_at_1200_by_900(chromium, generated, tmp_path):
    """At 1200×900 the page opens on the 3D scene: the browser's own layout puts most of
    the view inside the first screen, and the screenshot of that screen shows the robot
    (orange) and the volumes (blue) in it, below the one-line legend."""
    url = generated["path"].resolve().as_uri()
    dom = _run_chromium(chromium, url, "--dump-dom")
    box = re.search(r'data-scene-box="(-?\d+),(-?\d+),(\d+),(\d+)"', dom.stdout)
    assert box, dom.stderr[-2000:]
    left, top, width, height = map(int, box.groups())
    assert top < 300 and height >= 500 and top + height <= 900 + 0.2 * height
    assert width >= 1000
    shot = tmp_path / "first-screen.png"
    run = _run_chromium(chromium, url, f"--screenshot={shot}")
    assert shot.is_file(), run.stderr[-2000:]
    from matplotlib.image import imread

    pixels = imread(shot)[..., :3]
    assert pixels.shape[:2] == (900, 1200)
    view = pixels[top : min(900, top + height), left : left + width]
    red, green, blue = view[..., 0], view[..., 1], view[..., 2]
    coloured = view.max(axis=2) - view.min(axis=2) > 0.25
    orange = coloured & (red > 0.5) & (red > green + 0.2) & (green > blue)
    assert orange.mean() > 0.003, "no robot on the first screen"
    assert (coloured & (blue > red + 0.15)).sum() > 50, "no via-volume on the first screen"
    text = generated["text"]
    assert text.index('id="scene-frame"') < text.index('<section id="summary">')


def _overlaps(a, b):
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _plot_layout_problems(figure):
    """Titles outside the figure, and legends over a title or a text label, by the
    drawn extents of the artists (matplotlib's renderer)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(figure)  # the report's figures have no pyplot canvas
    canvas.draw()
    renderer = canvas.get_renderer()
    page = figure.bbox
    problems = []
    texts, legends = [], list(figure.legends)
    for ax in figure.axes:
        if not ax.get_visible():
            continue
        legends += [ax.get_legend()] if ax.get_legend() else []
        texts += [ax.title] + [t for t in ax.texts if t.get_visible()]
    texts += [figure._suptitle] if figure._suptitle else []
    for text in texts:
        if not text.get_text():
            continue
        extent = text.get_window_extent(renderer)
        if extent.x0 < page.x0 - 1 or extent.x1 > page.x1 + 1 or extent.y1 > page.y1 + 1:
            problems.append(f"clipped: {text.get_text()!r}")
        for legend in legends:
            if _overlaps(legend.get_window_extent(renderer), extent):
                problems.append(f"legend over {text.get_text()!r}")
    return problems


def test_no_legend_covers_a_label_and_no_title_is_clipped(small, small_result):
    from drakerelax.report.plots import figures

    for key, figure in figures(small_result, small).items():
        assert _plot_layout_problems(figure) == [], key


def test_a_plot_without_limits_says_why_in_one_line(ur5e):
    """The UR5e's long joint names made the old title of an empty frame run off both
    edges (the layout check above finds it); now the panel says why in one line."""
    from small_case import strict_ur5e_yaml

    from drakerelax.report.plots import figures

    scenario = dr.scenario_from_yaml(strict_ur5e_yaml(ur5e, 4, 3.0))
    result = dr.optimize(scenario, iterations=1)
    scenario.robot.acceleration_limits = np.full(scenario.robot.num_positions, np.inf)
    figure = figures(result, scenario)["limits"]
    velocity, acceleration = figure.axes[:2]
    assert velocity.axison and velocity.lines and not acceleration.axison
    (line,) = [t.get_text() for t in acceleration.texts]
    assert line.startswith("acceleration: nothing to plot, no joint has a limit on it")
    assert "\n" not in line and _plot_layout_problems(figure) == []


def test_legend_names_the_glyphs_of_this_task(small, generated):
    legend = re.search(r'<p class="legend">(.*?)</p>', generated["text"], re.S).group(1)
    apex = {tuple(np.round(v.apex, 9)) for v in small.volumes}
    assert len(apex) == 1  # the small arc's cones share the isocenter
    where = ", ".join(f"{x:.3g}" for x in next(iter(apex)))
    assert f"common apex of the {len(small.volumes)} cones at ({where}) m" in legend
    assert "isocenter / targets" not in legend and "pose balls" not in legend


# --- the command line -------------------------------------------------------------------------
def test_cli_optimize_report(tmp_path, capsys):
    from drakerelax.cli import main

    scenario = tmp_path / "small.yaml"
    scenario.write_text(small_carm_yaml())
    out = tmp_path / "out"
    assert (
        main(["optimize", str(scenario), "--iterations", "1", "--out", str(out), "--report"]) == 0
    )
    assert {"summary.json", "trajectory.csv", "via_points.json", "report.html"} <= {
        p.name for p in out.iterdir()
    }
    assert f"report written to {(out / 'report.html').resolve()}" in capsys.readouterr().out


def test_cli_demo_report_defaults_to_out(tmp_path, monkeypatch, capsys):
    from drakerelax.cli import main

    monkeypatch.chdir(tmp_path)
    main(["demo", "--case", "A", "--iterations", "0", "--report"])
    report = tmp_path / "out" / "case_a" / "report.html"
    assert report.is_file() and (report.parent / "summary.json").is_file()
    assert f"case A: report written to {report.resolve()}" in capsys.readouterr().out


def test_every_volume_type_is_drawn(tmp_path):
    """A path of all three volume types: the scene names each volume's glyphs."""
    robot = dr.Robot("package://drakerelax/robots/ur5e.urdf", "tool0")
    strict = dr.scenario_from_yaml(strict_ur5e_yaml(robot, count=3, duration=2.0))
    first, middle, last = strict.volumes
    X = middle.nominal_pose
    ball = dr.PoseBall(
        X.translation(), np.degrees(X.rotation().ToRollPitchYaw().vector()), 0.005, 5, 180
    )
    R_last = last.nominal_pose.rotation().matrix()
    cone = dr.TruncatedCone(
        last.position + 0.3 * R_last[:, 2], last.position, 0.005, 2, x_hint=R_last[:, 0]
    )
    scenario = dr.Scenario.from_parts(robot, strict.q_seed, [first, ball, cone], strict.motion_law)
    from drakerelax.report.scene import draw_volumes, new_meshcat

    meshcat = new_meshcat()
    try:
        roles = draw_volumes(meshcat, scenario.volumes, scale=0.1)
        for path in (
            "/volumes/000_fixed_pose/axes/axis",
            "/volumes/001_pose_ball/ball",
            "/volumes/001_pose_ball/axes/cone",
            "/volumes/002_truncated_cone/shell",
            "/targets/0",
        ):
            assert meshcat.HasPath(path), path
        assert roles == {"axis", "ball", "axis_cone", "volume", "target"}
    finally:
        del meshcat
        gc.collect()
    # and every volume can be reached: the whole scene builds
    from drakerelax.report import scene_html

    assert "embedded-json" in scene_html(dr.optimize(scenario, iterations=0), scenario)
