"""ROS 2 export: a ``trajectory_msgs/msg/JointTrajectory`` as YAML.

The file is the message itself, in the YAML that ``ros2 topic pub`` reads (PyYAML's
``safe_load``, YAML 1.1: every float is written with a decimal point, so ``1.0e-05`` is
a number and not a string)::

    ros2 topic pub --once /joint_trajectory_controller/joint_trajectory \\
        trajectory_msgs/msg/JointTrajectory "$(cat trajectory.ros2.yaml)"

``header.stamp`` is zero, which a ``joint_trajectory_controller`` reads as "start now";
``points[i].time_from_start`` is ``{sec, nanosec}`` (builtin_interfaces/Duration) of
t = k / rate, computed from the integer k. Positions in rad (m for prismatic joints),
velocities in rad/s, accelerations in rad/s²; ``effort`` is empty (not commanded).
The same points are the ``trajectory`` of a ``control_msgs/action/FollowJointTrajectory``
goal. The header and the joint names go through PyYAML's emitter (``safe_dump``), which
quotes and escapes any name; the points are numbers only; the leading comment is
escaped to printable ASCII.
"""

import math

import yaml

from drakerelax.io.program.text import comment_text

#: File name ``drakerelax export`` writes into OUT_DIR by default.
DEFAULT_NAME = "trajectory.ros2.yaml"
#: Default rate: the saved file's own (None).
DEFAULT_RATE_HZ = None


def yaml_float(value):
    """A float as YAML 1.1 reads it back as the same float (17 significant digits)."""
    value = float(value)
    if math.isnan(value):
        return ".nan"
    if math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    text = repr(value)
    mantissa, _, exponent = text.partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    return f"{mantissa}e{exponent}" if exponent else mantissa


def duration(k, rate_hz, t):
    """``(sec, nanosec)`` of t = k / rate_hz, from the integer k when on the grid."""
    nanoseconds = round(k * 1_000_000_000 / rate_hz) if k >= 0 else round(t * 1e9)
    return nanoseconds // 1_000_000_000, nanoseconds % 1_000_000_000


def _flow(values):
    return "[" + ", ".join(yaml_float(v) for v in values) + "]"


def render(program, frame_id=""):
    """The JointTrajectory YAML of a :class:`~drakerelax.io.program.saved.SampledProgram`."""
    segments = ", ".join(s["name"] for s in program.segments)
    head = yaml.safe_dump(
        {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": str(frame_id)},
         "joint_names": [str(n) for n in program.joint_names]},
        sort_keys=False, default_flow_style=None, width=1 << 30, allow_unicode=False,
    )  # fmt: skip
    lines = [
        comment_text(
            f"# trajectory_msgs/msg/JointTrajectory from drakerelax: {program.scenario}, "
            f"{len(program.t)} points at {program.rate_hz:g} Hz, "
            f"{program.t[-1]:.6g} s ({segments})"
        ),
        *head.rstrip("\n").split("\n"),
        "points:",
    ]
    for i in range(len(program.t)):
        sec, nanosec = duration(int(program.k[i]), program.rate_hz, program.t[i])
        lines += [
            f"- positions: {_flow(program.q[i])}",
            f"  velocities: {_flow(program.qd[i])}",
            f"  accelerations: {_flow(program.qdd[i])}",
            "  effort: []",
            f"  time_from_start: {{sec: {sec}, nanosec: {nanosec}}}",
        ]
    return "\n".join(lines) + "\n"
