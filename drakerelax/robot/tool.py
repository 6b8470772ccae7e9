"""The tool of a scenario (``robot.tool``): a frame welded to a frame of the robot, and
optionally a tool model with its own geometry welded there too, so the vendor's
description stays as it was published.

The tool frame's +z is the approach axis. A vendor whose tool convention differs turns
it with ``rpy_deg`` (URDF's fixed axes x, y, z, in degrees): KUKA's $TOOL approaches
along its +x, so a tool pointing along the flange's +x (``tool0``'s) is ``rpy_deg:
[0, 90, 0]``, which turns +z onto +x.
"""

from dataclasses import dataclass
from typing import Optional

from pydrake.math import RigidTransform
from pydrake.multibody.tree import FixedOffsetFrame

from drakerelax.errors import ModelError

#: The tool frame's name when ``robot.tool.name`` is not given.
DEFAULT_TOOL_NAME = "tcp"


@dataclass(frozen=True)
class Tool:
    """A tool frame ``name`` at ``X_PT`` in the robot frame ``parent``; ``model`` (a
    resolved file, or None) is welded with its root link at ``parent``."""

    parent: str
    X_PT: RigidTransform
    name: str = DEFAULT_TOOL_NAME
    model: Optional[str] = None


def root_body(plant, instance):
    """The body of a model instance that no joint of the instance moves (its root link)."""
    bodies = [plant.get_body(b) for b in plant.GetBodyIndices(instance)]
    children = {
        int(plant.get_joint(j).child_body().index()) for j in plant.GetJointIndices(instance)
    }
    roots = [b for b in bodies if int(b.index()) not in children]
    return roots[0] if roots else None


def add_tool(plant, tool, parent_frame, tool_instances):
    """Weld the tool model's root (``tool_instances``, already parsed) to ``parent_frame``
    and add the tool frame there; return the tool frame."""
    for instance in tool_instances:
        body = root_body(plant, instance)
        if body is None:
            raise ModelError("robot.tool.model: the tool model has no root link")
        plant.WeldFrames(parent_frame, body.body_frame(), RigidTransform())
    instance = parent_frame.model_instance()
    if plant.HasFrameNamed(tool.name, instance):
        raise ModelError(
            f"robot.tool.name: the model already has a frame '{tool.name}' (name the tool "
            "frame otherwise, or use robot.tool_frame for the model's own)"
        )
    return plant.AddFrame(FixedOffsetFrame(tool.name, parent_frame, tool.X_PT))
