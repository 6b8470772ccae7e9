"""``drakerelax list``: the bundled robots (with their joints and frames) and scenarios.

Read from the files themselves (URDF as XML, the scenarios' leading comments), so the
listing imports no Drake.
"""

import re
import xml.etree.ElementTree as ElementTree
from importlib import resources
from pathlib import Path

#: Characters of a listing line before its description is cut.
WIDTH = 100


def add_parser(sub):
    listing = sub.add_parser(
        "list", help="list the bundled robots (joints, frames) and scenarios, with descriptions"
    )
    listing.set_defaults(func=run)


def run(args):
    root = Path(str(resources.files("drakerelax.models")))
    print("robots (robot.model):")
    for path in sorted((root / "robots").glob("*.urdf")):
        print(_wrapped(f"  package://drakerelax/robots/{path.name}  ", _first_comment(path)))
        joints, frames = _joints_and_frames(path)
        print(_wrapped("    joints: ", ", ".join(joints), " " * 12))
        print(_wrapped("    frames: ", ", ".join(frames), " " * 12))
    print("scenarios (by name, or package://drakerelax/scenarios/<name>.yaml):")
    for path in sorted((root / "scenarios").glob("*.yaml")):
        print(_wrapped(f"  {path.stem}  ", _first_comment(path)))
    return 0


def _joints_and_frames(path):
    """The moving joints (with their type) and the links (frames) of a URDF file."""
    tree = ElementTree.parse(path).getroot()
    joints = [
        f"{j.get('name')} ({j.get('type')})"
        for j in tree.iter("joint")
        if j.get("type") not in ("fixed", None)
    ]
    frames = [link.get("name") for link in tree.iter("link")]
    return joints, frames


def _wrapped(head, text, indent="      "):
    """``text`` after ``head``, broken at spaces into lines of at most :data:`WIDTH`
    characters, the next lines indented by ``indent``."""
    lines, line = [], head
    for word in text.split(" "):
        if len(line) + len(word) > WIDTH and line.strip():
            lines.append(line.rstrip())
            line = indent
        line += word + " "
    lines.append(line.rstrip())
    return "\n".join(lines)


def _first_comment(path):
    """A model's or scenario's description: its leading comment's first paragraph."""
    text = path.read_text()
    if path.suffix == ".yaml":
        lines = [line.lstrip("# ").strip() for line in text.splitlines() if line.startswith("#")]
    else:
        start = text.find("<!--")
        body = text[start + 4 : text.find("-->", start)] if start >= 0 else ""
        lines = [line.strip() for line in body.splitlines()]
    while lines and not lines[0]:
        lines.pop(0)
    paragraph = " ".join(lines[: lines.index("")] if "" in lines else lines)
    return re.sub(r"\s+", " ", paragraph).strip()
