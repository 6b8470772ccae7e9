"""URScript export: a Universal Robots program that moves to the first configuration
with ``movej`` and then streams the trajectory with ``servoj`` at the controller period.

URScript takes joint angles in rad in the order base, shoulder, elbow, wrist 1, wrist 2,
wrist 3. The exporter writes the scenario's joints in the scenario's order, so that
order must be the UR's (it is for the bundled ``ur5e.urdf``: shoulder_pan, shoulder_lift,
elbow, wrist_1, wrist_2, wrist_3); another robot (six joints named otherwise, or not
six) is refused with a one-line error saying which joint is not a UR's. ``servoj`` is
called once per control period ``1 / rate`` (e-Series: 500 Hz, the default; CB3: 125 Hz)
with t equal to that period, so each call blocks for one period and the robot follows
the samples in real time; ``lookahead_time`` and ``gain`` are URScript's defaults.
Names appear only in comments, escaped to printable ASCII
(:func:`~drakerelax.io.program.text.comment_text`).
"""

import math
import re

from drakerelax.io.program.text import comment_text

#: File name ``drakerelax export`` writes into OUT_DIR by default.
DEFAULT_NAME = "program.script"
#: The e-Series controller rate; CB3 controllers run at 125 Hz.
DEFAULT_RATE_HZ = 500.0
#: movej to the first configuration: joint speed (rad/s) and acceleration (rad/s²),
#: deliberately slow (the robot may start anywhere).
MOVEJ_SPEED = 0.5
MOVEJ_ACCELERATION = 0.8
LOOKAHEAD_TIME = 0.1  #: s, servoj's default
GAIN = 300  #: servoj's default

_NAME = "drakerelax_program"
#: A UR arm's joints, base to wrist 3, as Universal Robots' descriptions name them (with
#: any prefix, and ``_joint`` or not).
UR_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")


def check_ur_arm(joint_names):
    """Raise ValueError (one line, why) unless the joints are a UR arm's, in its order."""
    names = list(joint_names)
    if len(names) != 6:
        raise ValueError(
            f"urscript: a UR arm has 6 joints, the trajectory has {len(names)} "
            f"({', '.join(names[:8])}{', ...' if len(names) > 8 else ''}); "
            "export --format ros2 takes any robot"
        )
    for name, expected in zip(names, UR_JOINTS):
        if not re.search(rf"(^|[^A-Za-z0-9]){expected}(_joint)?$", name):
            raise ValueError(
                f"urscript: not a UR arm: joint '{name}' where a UR has {expected}_joint "
                f"(its joints, base to wrist 3: {', '.join(UR_JOINTS)}); the trajectory's: "
                f"{', '.join(names)}; export --format ros2 takes any robot"
            )


def _pose(values):
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def render(program):
    """The URScript program of a :class:`~drakerelax.io.program.saved.SampledProgram`."""
    check_ur_arm(program.joint_names)
    dt = 1.0 / program.rate_hz
    segments = ", ".join(s["name"] for s in program.segments)
    lines = [
        comment_text(
            f"# URScript from drakerelax: {program.scenario}, {len(program.t)} configurations "
            f"at {program.rate_hz:g} Hz, {program.t[-1]:.6g} s ({segments})"
        ),
        "# Joint angles in rad, in the scenario's joint order, which must be the UR's",
        comment_text(
            "# base, shoulder, elbow, wrist 1, wrist 2, wrist 3: " + ", ".join(program.joint_names)
        ),
        f"def {_NAME}():",
        f"  dt = {repr(dt)}",
        f"  lookahead_time = {LOOKAHEAD_TIME!r}",
        f"  gain = {GAIN}",
        "  # to the first configuration (at rest), then stream every control period",
        f"  movej({_pose(program.q[0])}, a={MOVEJ_ACCELERATION!r}, v={MOVEJ_SPEED!r})",
    ]
    for i in range(1, len(program.t)):
        step = program.t[i] - program.t[i - 1]
        t_arg = "dt" if math.isclose(step, dt, rel_tol=1e-9) else repr(float(step))
        lines.append(f"  servoj({_pose(program.q[i])}, 0, 0, {t_arg}, lookahead_time, gain)")
    lines += ["  stopj(2.0)", "end", f"{_NAME}()"]
    return "\n".join(lines) + "\n"
