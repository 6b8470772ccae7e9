"""ROS 2 bag export: one ``trajectory_msgs/msg/JointTrajectory`` on a topic, in a rosbag2
folder (MCAP storage; ``rosbags`` writes it, no ROS installation needed)::

    drakerelax export out/a --format rosbag2 [--topic /joint_trajectory_controller/joint_trajectory]
    ros2 bag play out/a/trajectory.rosbag2

A bag has no argument-length limit, unlike ``ros2 topic pub "$(cat ...)"`` (Linux caps one
argument at 128 KiB; a 4 s, 250 Hz message is about 490 kB of YAML). The message is the
same as :mod:`~drakerelax.io.program.ros2`'s: ``header.stamp`` zero ("start now" to a
``joint_trajectory_controller``), ``points[i].time_from_start`` from the integer grid
index, positions exactly trajectory.csv's values on the file's rows, velocities and
accelerations from the saved spline, ``effort`` empty. It is recorded at bag time 0 ns,
so the same result gives the same bag.
"""

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from drakerelax.errors import DrakeRelaxError
from drakerelax.io.program.ros2 import duration

#: Folder name ``drakerelax export`` writes into OUT_DIR by default.
DEFAULT_NAME = "trajectory.rosbag2"
#: Default rate: the saved file's own (None).
DEFAULT_RATE_HZ = None
#: The topic a ros2_control ``joint_trajectory_controller`` listens on by default.
DEFAULT_TOPIC = "/joint_trajectory_controller/joint_trajectory"
MSGTYPE = "trajectory_msgs/msg/JointTrajectory"
#: rosbag2 metadata version 8 (Iron and later read it; the newest ``rosbags`` writes).
BAG_VERSION = 8


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)  # JointTrajectory is the same in every distro


def message(program, frame_id=""):
    """The JointTrajectory of a :class:`~drakerelax.io.program.saved.SampledProgram`,
    as a ``rosbags`` message object of the ROS 2 type store."""
    store = _typestore()
    types = store.types
    Time, Duration = types["builtin_interfaces/msg/Time"], types["builtin_interfaces/msg/Duration"]
    points = []
    for i in range(len(program.t)):
        sec, nanosec = duration(int(program.k[i]), program.rate_hz, program.t[i])
        points.append(
            types["trajectory_msgs/msg/JointTrajectoryPoint"](
                positions=np.ascontiguousarray(program.q[i], dtype=np.float64),
                velocities=np.ascontiguousarray(program.qd[i], dtype=np.float64),
                accelerations=np.ascontiguousarray(program.qdd[i], dtype=np.float64),
                effort=np.zeros(0, np.float64),
                time_from_start=Duration(sec=int(sec), nanosec=int(nanosec)),
            )
        )
    header = types["std_msgs/msg/Header"](stamp=Time(sec=0, nanosec=0), frame_id=frame_id)
    return types[MSGTYPE](
        header=header, joint_names=list(map(str, program.joint_names)), points=points
    )


def check_topic(topic, where="topic"):
    """A ROS 2 topic name (absolute or relative, tokens of letters, digits, ``_``);
    ``where`` names the argument in the message."""
    tokens = topic.lstrip("/").split("/") if isinstance(topic, str) else [""]
    if not all(t and (t[0].isalpha() or t[0] == "_") and t.replace("_", "").isalnum()
               for t in tokens) or "//" in topic:  # fmt: skip
        raise DrakeRelaxError(
            f"{where}: {topic!r} is not a ROS 2 topic name (e.g. {DEFAULT_TOPIC})"
        )
    return topic


def write(program, path, topic=DEFAULT_TOPIC):
    """Write the bag folder ``path`` (replacing one that is there) atomically: the bag is
    written beside it and renamed into place. Returns ``path``."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    topic = check_topic(topic or DEFAULT_TOPIC)
    path = Path(path)
    store = _typestore()
    data = store.serialize_cdr(message(program), MSGTYPE)
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp"))
    try:
        bag = staging / path.name
        with Writer(bag, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as writer:
            connection = writer.add_connection(topic, MSGTYPE, typestore=store)
            writer.write(connection, 0, data)
        old = None
        if path.exists():
            if not (path / "metadata.yaml").is_file():
                raise DrakeRelaxError(f"{path}: exists and is not a rosbag2 folder")
            old = staging / "old"
            os.replace(path, old)
        os.replace(bag, path)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return path
