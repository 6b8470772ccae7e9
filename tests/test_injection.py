"""No injection through names: a name with a newline, ``#``, quotes or a control
character is refused where it is loaded (scenario file, robot model, result files), and
every export format quotes or escapes what it writes, so each exported file parses back
to exactly the statements (URScript) or keys (ROS 2 YAML) a clean file has, with the
names intact where they are data."""

import re

import numpy as np
import pytest
import yaml
from test_rosbag2 import read_bag

from drakerelax.errors import DrakeRelaxError
from drakerelax.io.program import FORMATS, SavedTrajectory, render

EVIL = [
    'ur5e\npopup("INJECTED")\n#',
    "a\rb",
    "x#y",
    'it\'s "quoted"',
    "bell\x07",
    "nul\x00x",
    "sep\u2028popup(1)",
    "tab\tx",
    "é ünïcødé",
    "'; popup(1); #",
    "{key: value}, [x]",
]
PRINTABLE = [name for name in EVIL if name.isprintable()]
#: The statements of an exported URScript program besides comments.
URSCRIPT_LINE = re.compile(
    r"(def drakerelax_program\(\):|  dt = \S+|  lookahead_time = \S+|  gain = \d+"
    r"|  movej\(\[[-0-9.e, ]+\], a=\S+, v=\S+\)"
    r"|  servoj\(\[[-0-9.e, ]+\], 0, 0, \S+, lookahead_time, gain\)"
    r"|  stopj\(2\.0\)|end|drakerelax_program\(\)|  # [ -~]*)"
)
JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
          "wrist_2_joint", "wrist_3_joint"]  # fmt: skip


def _saved(joint_names, scenario="clean"):
    rows = "".join(f"{k / 100!r}," + ",".join(["0.0"] * 6) + "\n" for k in range(11))
    csv_text = "t," + ",".join(joint_names) + "\n" + rows
    return SavedTrajectory(
        csv_text, {"sample_rate_hz": 100.0, "duration_s": 0.1, "scenario": scenario}
    )


def _check_urscript(text):
    for line in text.splitlines():
        assert line.startswith("#") or URSCRIPT_LINE.fullmatch(line), repr(line)
        if line.startswith("#"):
            assert all(" " <= c <= "~" for c in line), repr(line)  # printable ASCII only
    assert "popup" not in "\n".join(ln for ln in text.splitlines() if not ln.startswith("#"))


@pytest.mark.parametrize("name", EVIL)
def test_a_scenario_name_with_a_line_break_or_control_character_is_refused(name):
    from drakerelax.scenario.yaml_checks import parse_spec

    text = yaml.safe_dump({"name": name, "robot": {"model": "x.urdf"}}, allow_unicode=True)
    if name.isprintable():
        assert parse_spec(text).name == name
    else:
        with pytest.raises(DrakeRelaxError, match=r"^name: .*line break or a control") as error:
            parse_spec(text)
        assert "\n" not in str(error.value)


@pytest.mark.parametrize("name", EVIL)
def test_a_joint_or_scenario_name_in_result_files_is_refused_or_escaped(name, tmp_path):
    joints = [name] + JOINTS[1:]
    if not name.isprintable():
        with pytest.raises(DrakeRelaxError) as error:
            _saved(joints)
        assert "\n" not in str(error.value)
        with pytest.raises(DrakeRelaxError):
            _saved(JOINTS, scenario=name)
        return
    if "," in name:  # the CSV's delimiter: models may not have such a joint name
        with pytest.raises(DrakeRelaxError, match="fields, the header has"):
            _saved(joints)
        joints = JOINTS
    for saved in (_saved(joints), _saved(JOINTS, scenario=name)):
        for format in FORMATS:
            if format == "rosbag2":  # a binary bag: the names are CDR strings, read back whole
                bag = FORMATS[format].write(saved.sample(), tmp_path / "bag", None)
                ((_, _, _, message),) = read_bag(bag)
                assert list(message.joint_names) == list(saved.joint_names)
                continue
            if format == "urscript" and list(saved.joint_names) != JOINTS:
                # not a UR's joint names: no UR program, a one-line error (issue 21)
                with pytest.raises(DrakeRelaxError, match="urscript: not a UR arm") as error:
                    render(saved, format)
                assert "\n" not in str(error.value)
                continue
            text = render(saved, format)
            if format == "ros2":
                message = yaml.safe_load(text)
                assert set(message) == {"header", "joint_names", "points"}
                assert message["joint_names"] == list(saved.joint_names)
                assert len(message["points"]) == 11
                assert text.splitlines()[0].startswith("# ") and all(
                    " " <= c <= "~" for c in text.splitlines()[0]
                )
            else:
                _check_urscript(text)
        if saved.scenario == name:
            ascii_comment = "".join(c if " " <= c <= "~" else f"\\u{ord(c):04x}" for c in name)
            assert ascii_comment in render(saved, "urscript").splitlines()[0]


def test_a_frame_id_is_quoted_by_the_emitter():
    from drakerelax.io.program import ros2

    program = _saved(JOINTS).sample()
    for frame in PRINTABLE + ["a\nb: c"]:
        assert yaml.safe_load(ros2.render(program, frame_id=frame))["header"]["frame_id"] == frame


@pytest.mark.parametrize(
    "name", ["shoulder_pan_joint&#10;popup(&quot;x&quot;)", "pan&#9;x", "pan,x"]
)
def test_a_model_joint_name_with_a_line_break_control_character_or_comma_is_refused(tmp_path, name):
    from importlib.resources import files

    from drakerelax.robot.robot import Robot

    urdf = (files("drakerelax.models") / "robots" / "ur5e.urdf").read_text()
    (tmp_path / "evil.urdf").write_text(
        urdf.replace('joint name="shoulder_pan_joint"', f'joint name="{name}"').replace(
            'joint="shoulder_pan_joint"', f'joint="{name}"'
        )
    )
    with pytest.raises(DrakeRelaxError, match="joint name .* line break, a control") as error:
        Robot(str(tmp_path / "evil.urdf"), "tool0")
    assert "\n" not in str(error.value)


def test_escaping_leaves_the_numbers_alone():
    saved = _saved(JOINTS, scenario="x#y")
    message = yaml.safe_load(render(saved, "ros2"))
    np.testing.assert_array_equal(message["points"][3]["positions"], np.zeros(6))
