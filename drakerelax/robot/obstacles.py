"""Fixed obstacles of the workcell: boxes, cylinders and spheres welded to the world.

A scenario's ``environment`` lists them (poses like ``pose_ball``'s: a position in m and
roll-pitch-yaw in degrees); each becomes collision and illustration geometry on the
plant's world body, so Drake's scene graph answers signed-distance queries against the
robot, and the report draws them. One obstacle type is one spec dataclass here, named
by its scenario key in :data:`OBSTACLE_TYPES`.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import Box, Cylinder, Sphere
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import CoulombFriction

from drakerelax.errors import ScenarioError, positive, vector3

#: Colour (r, g, b, a) of the obstacles in the report's scene.
OBSTACLE_RGBA = (0.55, 0.55, 0.60, 0.55)
#: Prefix of the obstacles' geometry names in the scene graph (pairs name them).
NAME_PREFIX = "obstacle::"


@dataclass
class BoxSpec:
    """``environment[i].box``: a box of edge lengths ``size`` (m) centred at the pose."""

    name: str = ""
    position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    size: list[float] = field(default_factory=list)

    def shape(self, where):
        lx, ly, lz = (
            positive(v, f"{where}.size", ScenarioError)
            for v in vector3(self.size, f"{where}.size", ScenarioError)
        )
        return Box(lx, ly, lz)


@dataclass
class CylinderSpec:
    """``environment[i].cylinder``: radius and length (m), its axis the pose's z axis."""

    name: str = ""
    position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    radius: float = 0.0
    length: float = 0.0

    def shape(self, where):
        return Cylinder(
            positive(self.radius, f"{where}.radius", ScenarioError),
            positive(self.length, f"{where}.length", ScenarioError),
        )


@dataclass
class SphereSpec:
    """``environment[i].sphere``: radius (m) about ``position``."""

    name: str = ""
    position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    radius: float = 0.0

    def shape(self, where):
        return Sphere(positive(self.radius, f"{where}.radius", ScenarioError))


#: The obstacle types by their scenario key (``environment[i].<kind>``).
OBSTACLE_TYPES = {"box": BoxSpec, "cylinder": CylinderSpec, "sphere": SphereSpec}

#: Obstacles larger than this (m, any dimension) are rejected as a likely unit mistake.
MAX_SIZE_M = 1000.0


@dataclass(frozen=True)
class Obstacle:
    """A checked obstacle: its name, Drake shape and pose in the world."""

    name: str
    kind: str
    shape: object
    X_WO: RigidTransform


def obstacle(kind, spec, where):
    """The checked :class:`Obstacle` of one ``environment`` entry."""
    if not spec.name or not spec.name.strip():
        raise ScenarioError(f"{where}.name: missing (each obstacle needs a name)")
    position = vector3(spec.position, f"{where}.position", ScenarioError)
    rpy = vector3(getattr(spec, "rpy_deg", [0.0, 0.0, 0.0]), f"{where}.rpy_deg", ScenarioError)
    if np.any(np.abs(position) > MAX_SIZE_M):
        raise ScenarioError(f"{where}.position: farther than {MAX_SIZE_M:g} m from the origin")
    shape = spec.shape(where)
    extents = [
        getattr(shape, f)()
        for f in ("width", "depth", "height", "radius", "length")
        if hasattr(shape, f)
    ]
    if max(extents) > MAX_SIZE_M:
        raise ScenarioError(f"{where}: larger than {MAX_SIZE_M:g} m (sizes are in metres)")
    X_WO = RigidTransform(RollPitchYaw(np.radians(rpy)), position)
    return Obstacle(spec.name.strip(), kind, shape, X_WO)


def check_names(obstacles, where="environment"):
    """Raise on a duplicate obstacle name (pairs of the clearance report name them)."""
    seen = set()
    for i, o in enumerate(obstacles):
        if o.name in seen:
            raise ScenarioError(f"{where}[{i}].name: duplicate obstacle name '{o.name}'")
        seen.add(o.name)


def add_obstacles(plant, obstacles):
    """Register each obstacle on the world body of ``plant`` (not yet finalised): collision
    geometry for the distance queries, illustration geometry for the scene."""
    for o in obstacles:
        name = NAME_PREFIX + o.name
        plant.RegisterCollisionGeometry(
            plant.world_body(), o.X_WO, o.shape, name, CoulombFriction(1.0, 1.0)
        )
        plant.RegisterVisualGeometry(
            plant.world_body(), o.X_WO, o.shape, name, np.array(OBSTACLE_RGBA)
        )
