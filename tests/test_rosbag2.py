"""The ROS 2 bag route (issue 23): ``export --format rosbag2`` writes a bag that
``rosbags`` reads back as one ``trajectory_msgs/msg/JointTrajectory`` on the topic asked
for, whose positions are trajectory.csv's rows bit for bit, whose times are the rows'
times in whole nanoseconds, and whose message is the ros2 YAML export's, field by field."""

import numpy as np
import pytest
import yaml
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from test_export import read_csv, saved, saved_ur  # noqa: F401 (the module fixtures)

import drakerelax as dr
from drakerelax.io.program import export

STORE = get_typestore(Stores.ROS2_HUMBLE)


def read_bag(path):
    """[(topic, msgtype, timestamp, message)] of every message in the bag at ``path``."""
    out = []
    with Reader(path) as reader:
        for connection, timestamp, raw in reader.messages():
            message = STORE.deserialize_cdr(raw, connection.msgtype)
            out.append((connection.topic, connection.msgtype, timestamp, message))
    return out


@pytest.mark.parametrize("which", ["motion", "program"])
def test_bag_is_the_csv_bit_for_bit(saved, which):  # noqa: F811
    folder = saved[0]
    path = export(folder / which, "rosbag2")
    assert path == folder / which / "trajectory.rosbag2" and (path / "metadata.yaml").is_file()
    ((topic, msgtype, timestamp, message),) = read_bag(path)
    assert topic == "/joint_trajectory_controller/joint_trajectory"
    assert msgtype == "trajectory_msgs/msg/JointTrajectory" and timestamp == 0
    names, t, rows = read_csv(folder / which / "trajectory.csv")
    assert message.joint_names == names
    assert (message.header.stamp.sec, message.header.stamp.nanosec) == (0, 0)
    assert len(message.points) == len(t)
    positions = np.array([p.positions for p in message.points])
    assert positions.dtype == np.float64
    np.testing.assert_array_equal(positions, rows)  # bit for bit
    nanoseconds = np.array(
        [p.time_from_start.sec * 10**9 + p.time_from_start.nanosec for p in message.points]
    )
    np.testing.assert_array_equal(nanoseconds, np.round(t * 1e9).astype(np.int64))
    # Velocities: against the CSV's own central differences (the spline's are 2nd order).
    velocities = np.array([p.velocities for p in message.points])
    central = (rows[2:] - rows[:-2]) / (t[2:] - t[:-2])[:, None]
    assert np.max(np.abs(velocities[1:-1] - central)) < 1e-3 * max(1.0, np.abs(central).max())
    assert all(len(p.effort) == 0 for p in message.points)


def test_bag_message_is_the_ros2_yaml_message(saved, tmp_path):  # noqa: F811
    folder = saved[0]
    text = yaml.safe_load(export(folder / "motion", "ros2", out=tmp_path / "m.yaml").read_text())
    ((_, _, _, message),) = read_bag(export(folder / "motion", "rosbag2", out=tmp_path / "bag"))
    assert message.joint_names == text["joint_names"]
    for point, written in zip(message.points, text["points"], strict=True):
        for key in ("positions", "velocities", "accelerations"):
            assert getattr(point, key).tolist() == written[key]
        assert point.time_from_start.sec == written["time_from_start"]["sec"]
        assert point.time_from_start.nanosec == written["time_from_start"]["nanosec"]


def test_topic_rate_and_replacing_a_bag(saved, tmp_path):  # noqa: F811
    folder, result = saved[0], saved[1]
    path = result.export(tmp_path / "b", "RosBag2", topic="/arm/follow", rate_hz=50)
    ((topic, _, _, message),) = read_bag(path)
    assert topic == "/arm/follow"
    assert len(message.points) == int(round(result.duration_s * 50)) + 1
    again = result.export(tmp_path / "b", "rosbag2")  # the bag is replaced, not refused
    ((topic, _, _, _),) = read_bag(again)
    assert again == path and topic == "/joint_trajectory_controller/joint_trajectory"
    assert [p.name for p in tmp_path.iterdir()] == ["b"]  # no staging folder left
    saved_bag = export(folder / "motion", "rosbag2", out=tmp_path / "c")
    ((_, _, _, from_files),) = read_bag(saved_bag)
    np.testing.assert_array_equal(
        np.array([p.positions for p in from_files.points]),
        np.array(
            [p.positions for p in read_bag(result.export(tmp_path / "d", "rosbag2"))[0][3].points]
        ),
    )


def test_format_and_topic_messages_name_the_python_arguments(saved, saved_ur, tmp_path):  # noqa: F811
    result = saved[1]
    with pytest.raises(dr.DrakeRelaxError, match=r"^format='ros3': unknown format \(known: "):
        result.export(tmp_path / "x", "ros3")
    with pytest.raises(dr.DrakeRelaxError, match=r"^topic: 'no spaces' is not a ROS 2 topic"):
        result.export(tmp_path / "x", "rosbag2", topic="no spaces")
    with pytest.raises(dr.DrakeRelaxError, match=r"^topic: only the rosbag2 format"):
        result.export(tmp_path / "x", "urscript", topic="/a")
    ur = saved_ur[1]  # a UR program needs a UR arm (issue 21)
    assert "# URScript from drakerelax" in ur.export(tmp_path / "u.script", "URScript").read_text()


def test_cli_export_rosbag2(saved, tmp_path):  # noqa: F811
    from small_case import run_cli

    from drakerelax.cli import export as cli_export
    from drakerelax.io.program import FORMATS

    assert tuple(sorted(FORMATS)) == cli_export.FORMATS  # --help lists them without importing
    folder = saved[0]
    bag = tmp_path / "bag"
    done = run_cli("export", folder / "motion", "--format", "RosBag2", "--topic", "/ur/traj",
                   "--out", bag)  # fmt: skip
    assert done.returncode == 0, done.stderr
    ((topic, _, _, message),) = read_bag(bag)
    names, _, rows = read_csv(folder / "motion" / "trajectory.csv")
    assert topic == "/ur/traj" and message.joint_names == names
    np.testing.assert_array_equal(np.array([p.positions for p in message.points]), rows)
    bad = run_cli("export", folder / "motion", "--format", "urscript", "--topic", "/a")
    assert bad.returncode == 2 and "--topic: only the rosbag2 format" in bad.stderr
