"""Robot-program export: the exported file is parsed back and compared with
trajectory.csv (positions on its rows, velocities against its central differences,
times as k / rate); the ROS 2 file's field names and types are checked against the
message definitions, and it loads with PyYAML's safe_load as ``ros2 topic pub`` does."""

import csv
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml
from small_case import small_carm_yaml, strict_ur5e_yaml
from test_approach import with_home

import drakerelax as dr
from drakerelax.io.program import export

#: The reference: the .msg definitions (ROS 2 Humble/Jazzy), comments stripped.
MESSAGES = {
    "trajectory_msgs/JointTrajectory": """
        std_msgs/Header header
        string[] joint_names
        JointTrajectoryPoint[] points
    """,
    "trajectory_msgs/JointTrajectoryPoint": """
        float64[] positions
        float64[] velocities
        float64[] accelerations
        float64[] effort
        builtin_interfaces/Duration time_from_start
    """,
    "builtin_interfaces/Duration": """
        int32 sec
        uint32 nanosec
    """,
    "builtin_interfaces/Time": """
        int32 sec
        uint32 nanosec
    """,
    "std_msgs/Header": """
        builtin_interfaces/Time stamp
        string frame_id
    """,
}


def fields(message):
    out = {}
    for line in MESSAGES[message].strip().splitlines():
        kind, name = line.split()
        out[name] = kind
    return out


def check_message(value, message, where="msg"):
    """Raise AssertionError unless ``value`` (parsed YAML) fits the message type."""
    package = message.split("/")[0]
    spec = fields(message)
    assert isinstance(value, dict), where
    assert set(value) <= set(spec), f"{where}: unknown fields {set(value) - set(spec)}"
    for name, kind in spec.items():
        assert name in value, f"{where}.{name}: missing"
        check_field(value[name], kind, package, f"{where}.{name}")


def check_field(value, kind, package, where):
    if kind.endswith("[]"):
        assert isinstance(value, list), where
        for i, item in enumerate(value):
            check_field(item, kind[:-2], package, f"{where}[{i}]")
    elif kind == "float64":
        assert isinstance(value, float), f"{where}: {value!r} is not a float64"
    elif kind == "int32":
        assert isinstance(value, int) and -(2**31) <= value < 2**31, where
    elif kind == "uint32":
        assert isinstance(value, int) and 0 <= value < 2**32, where
    elif kind == "string":
        assert isinstance(value, str), where
    else:
        full = kind if "/" in kind else f"{package}/{kind}"
        check_message(value, full, where)


def read_csv(path):
    with open(path) as stream:
        rows = list(csv.reader(stream))
    header = rows[0]
    width = len(header) - (header[-1] == "segment")
    data = np.array([r[:width] for r in rows[1:]], float)
    return header[1:width], data[:, 0], data[:, 1:]


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """The small case saved twice: the motion alone, and the whole program."""
    folder = tmp_path_factory.mktemp("export")
    scenario = dr.scenario_from_yaml(with_home(small_carm_yaml()))
    result = dr.optimize(scenario, iterations=1)
    result.save(folder / "motion")
    robot = scenario.robot
    program = dr.robot_program(
        result.trajectory,
        scenario.home,
        robot.velocity_limits,
        robot.acceleration_limits,
        robot.jerk_limits,
        scenario.sample_rate_hz,
    )
    with_program = result.with_program(program)
    with_program.save(folder / "program")
    return folder, result, with_program, scenario


@pytest.fixture(scope="module")
def saved_ur(tmp_path_factory, ur5e):
    """A UR5e path (four fixed poses) saved twice: the motion alone, and the program."""
    folder = tmp_path_factory.mktemp("export_ur")
    text = strict_ur5e_yaml(ur5e, 4, 2.0).replace(
        "acceleration_limits:", "home: [0.0, -1.57, 1.57, -1.57, -1.57, 0.0], acceleration_limits:"
    )
    scenario = dr.scenario_from_yaml(text)
    result = dr.optimize(scenario, iterations=1)
    result.save(folder / "motion")
    robot = scenario.robot
    program = dr.robot_program(
        result.trajectory,
        scenario.home,
        robot.velocity_limits,
        robot.acceleration_limits,
        robot.jerk_limits,
        scenario.sample_rate_hz,
    )
    with_program = result.with_program(program)
    with_program.save(folder / "program")
    return folder, result, with_program, scenario


def load_ros2(path):
    text = path.read_text()
    return yaml.safe_load(text)  # what ros2 topic pub uses to read the message


@pytest.mark.parametrize("which", ["motion", "program"])
def test_ros2_file_is_the_csv(saved, which):
    folder = saved[0]
    path = export(folder / which, "ros2")
    message = load_ros2(path)
    check_message(message, "trajectory_msgs/JointTrajectory")
    names, t, q = read_csv(folder / which / "trajectory.csv")
    assert message["joint_names"] == names
    points = message["points"]
    assert len(points) == len(t)
    positions = np.array([p["positions"] for p in points])
    np.testing.assert_array_equal(positions, q)  # the file's own rows, bit for bit
    # time_from_start = k / rate exactly, from the integer k.
    rate = 250
    for k, point in enumerate(points):
        d = point["time_from_start"]
        assert d["sec"] * 1_000_000_000 + d["nanosec"] == k * 4_000_000
    # Velocities and accelerations against the CSV's own differences, inside each segment.
    velocities = np.array([p["velocities"] for p in points])
    accelerations = np.array([p["accelerations"] for p in points])
    central = (q[2:] - q[:-2]) * rate / 2
    assert np.max(np.abs(velocities[1:-1] - central)) < 2e-3
    second = (q[2:] - 2 * q[1:-1] + q[:-2]) * rate**2
    assert np.median(np.abs(accelerations[1:-1] - second)) < 1e-2
    np.testing.assert_allclose(velocities[[0, -1]], 0.0, atol=1e-12)  # at rest at the ends
    assert message["header"]["stamp"] == {"sec": 0, "nanosec": 0}


def test_ros2_at_a_lower_rate(saved, tmp_path):
    folder = saved[0]
    path = export(folder / "program", "ros2", rate_hz=50, out=tmp_path / "t.yaml")
    message = load_ros2(path)
    _, t, q = read_csv(folder / "program" / "trajectory.csv")
    points = message["points"]
    # Every 5th CSV row (50 Hz of 250 Hz), the program home -> motion -> home, and its
    # last row when the program's end is off the 50 Hz grid.
    expected = q[::5] if (len(t) - 1) % 5 == 0 else np.vstack([q[::5], q[-1:]])
    np.testing.assert_array_equal(np.array([p["positions"] for p in points]), expected)
    assert points[-1]["time_from_start"] == {"sec": int(t[-1]), "nanosec": round(t[-1] % 1 * 1e9)}
    home = saved[3].home
    np.testing.assert_allclose(points[0]["positions"], home, atol=1e-12)
    np.testing.assert_allclose(points[-1]["positions"], home, atol=1e-12)


def test_ros2_floats_stay_floats():
    from drakerelax.io.program.ros2 import yaml_float

    for value in [1e-05, 0.0, -3.0, 1e16, 123.456, -2.5e-300]:
        text = yaml_float(value)
        parsed = yaml.safe_load(f"x: {text}")["x"]
        assert isinstance(parsed, float) and parsed == value, text


def parse_urscript(text):
    movej = re.search(r"movej\(\[([^\]]*)\]", text)
    first = np.array([float(v) for v in movej.group(1).split(",")])
    servo = re.findall(r"servoj\(\[([^\]]*)\], 0, 0, (\S+), lookahead_time, gain\)", text)
    q = np.array([[float(v) for v in s.split(",")] for s, _ in servo])
    steps = [s[1] for s in servo]
    dt = float(re.search(r"^  dt = (\S+)$", text, re.M).group(1))
    return first, q, steps, dt


@pytest.mark.parametrize("which", ["motion", "program"])
def test_urscript_streams_the_csv_at_500_hz(saved_ur, which):
    folder = saved_ur[0]
    path = export(folder / which, "urscript")
    text = path.read_text()
    first, q, steps, dt = parse_urscript(text)
    _, t, rows = read_csv(folder / which / "trajectory.csv")
    assert dt == 0.002 and set(steps) == {"dt"}
    np.testing.assert_array_equal(first, rows[0])
    # 500 Hz = every CSV row and a point between each two.
    assert len(q) + 1 == 2 * (len(rows) - 1) + 1
    np.testing.assert_array_equal(q[1::2], rows[1:])
    middle = 0.5 * (rows[:-1] + rows[1:])
    assert np.max(np.abs(q[0::2] - middle)) < 1e-4
    assert "base, shoulder, elbow, wrist 1, wrist 2, wrist 3" in text
    assert text.rstrip().endswith("drakerelax_program()")


def test_urscript_at_the_cb3_rate(saved_ur, tmp_path):
    folder = saved_ur[0]
    path = export(folder / "motion", "urscript", rate_hz=125, out=tmp_path)
    assert path == tmp_path / "program.script"
    first, q, _, dt = parse_urscript(path.read_text())
    _, _, rows = read_csv(folder / "motion" / "trajectory.csv")
    assert dt == 0.008
    np.testing.assert_array_equal(q, rows[2::2])


@pytest.mark.parametrize("fmt", ["ros2", "urscript"])
def test_result_export_is_save_then_export(saved, saved_ur, tmp_path, fmt):
    folder, _, with_program, _ = saved_ur if fmt == "urscript" else saved
    path = with_program.export(tmp_path / f"p.{fmt}", fmt)
    assert path.read_text() == export(folder / "program", fmt).read_text()


def test_urscript_refuses_a_robot_that_is_not_a_ur(saved, tmp_path):
    """The C-arm robot (KUKA-type joints joint_a1 ... joint_a6) gets no UR program; the
    ROS 2 export takes it."""
    folder = saved[0]
    with pytest.raises(dr.DrakeRelaxError) as caught:
        export(folder / "motion", "urscript", out=tmp_path)
    message = str(caught.value)
    assert "\n" not in message and "not a UR arm" in message and "'joint_a1'" in message
    assert "shoulder_pan_joint" in message and not (tmp_path / "program.script").exists()
    assert export(folder / "motion", "ros2", out=tmp_path).is_file()


def test_cli_export(saved, saved_ur, tmp_path):
    folder = saved_ur[0]
    out = tmp_path / "prog.script"

    def run(*args):
        return subprocess.run(
            [sys.executable, "-m", "drakerelax", "export", *map(str, args)],
            capture_output=True,
            text=True,
            timeout=300,
        )

    completed = run(folder / "program", "--format", "urscript", "--out", out)
    assert completed.returncode == 0, completed.stderr
    assert out.is_file() and "urscript program written to" in completed.stdout
    refused = run(saved[0] / "motion", "--format", "urscript", "--out", tmp_path / "no.script")
    assert refused.returncode == 2 and len(refused.stderr.strip().splitlines()) == 1
    assert "not a UR arm" in refused.stderr and not (tmp_path / "no.script").exists()
    missing = run(tmp_path / "nothing", "--format", "ros2")
    assert missing.returncode == 2 and len(missing.stderr.strip().splitlines()) == 1
    assert "trajectory.csv: not found" in missing.stderr
    bad_rate = run(saved[0] / "motion", "--format", "ros2", "--rate", "0")
    assert bad_rate.returncode == 2 and "--rate" in bad_rate.stderr


def test_urscript_needs_six_joints(tmp_path):
    from drakerelax.errors import DrakeRelaxError
    from drakerelax.io.program import SavedTrajectory, render

    csv_text = "t,a,b\n" + "".join(f"{k / 250!r},0.0,0.0\n" for k in range(10))
    saved = SavedTrajectory(csv_text, {"sample_rate_hz": 250, "duration_s": 0.036})
    with pytest.raises(DrakeRelaxError, match="6 joints"):
        render(saved, "urscript")
