"""The collision geometry of a robot and its workcell, as the search's clearance model
reads it from Drake's scene graph: the robot's as spheres, the obstacles' as primitives.

A robot geometry that is a sphere is kept as it is (the bundled models place theirs by
hand). Any other shape -- box, cylinder, capsule, ellipsoid, mesh (its convex hull, as
Drake's proximity queries take it) -- is replaced by its cover from
:mod:`drakerelax.check.sphere_cover`: spheres that contain the shape and reach at most
``robot.sphere_tolerance`` beyond it. The obstacles (geometry on bodies that do not
move with q: the scenario's ``environment`` and the model's own world-welded parts) are
boxes, cylinders and spheres, whose distances have closed forms.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import Box, Cylinder, Role, Sphere
from pydrake.multibody.tree import BodyIndex

from drakerelax.check.sphere_cover import DEFAULT_TOLERANCE, shape_spheres
from drakerelax.errors import ModelError
from drakerelax.robot.obstacles import NAME_PREFIX


def short_name(name):
    """A geometry's name without Drake's model-instance scope (``ur5e::x`` → ``x``)."""
    name = name.split("::", 1)[1] if "::" in name else name
    return name[len(NAME_PREFIX) :] if name.startswith(NAME_PREFIX) else name


def moving_bodies(plant, robot):
    """Indices of the bodies whose pose depends on q, and of the base body: the robot.
    Other bodies are welded to the world (the model's own fixed obstacles)."""
    context = plant.CreateDefaultContext()
    bodies = [plant.get_body(BodyIndex(i)) for i in range(plant.num_bodies())]
    poses = [plant.EvalBodyPoseInWorld(context, b).GetAsMatrix4() for b in bodies]
    plant.SetPositions(context, plant.GetPositions(context) + 0.1)
    moving = {
        i
        for i, b in enumerate(bodies)
        if not np.allclose(poses[i], plant.EvalBodyPoseInWorld(context, b).GetAsMatrix4())
    }
    base = plant.GetFrameByName(robot.base_frame_name).body()
    return moving | {int(base.index())}


@dataclass
class CollisionGeometry:
    """The robot's spheres and the obstacles.

    ``spheres``: ``(body index, centre in the body frame (3,), radius, geometry id,
    generated)`` each (generated: part of a cover); ``obstacles``: ``(kind, X_WO, half
    sizes, geometry id, name)`` each; ``covered``: names of the robot geometries that
    were replaced by covers, and ``tolerance`` (m) their bound beyond the surface.
    """

    spheres: list = field(default_factory=list)
    obstacles: list = field(default_factory=list)
    covered: list = field(default_factory=list)
    tolerance: float = DEFAULT_TOLERANCE

    def note(self):
        """One line for the result's notes when any geometry was covered, else None."""
        if not self.covered:
            return None
        count = sum(1 for s in self.spheres if s[4])
        names = ", ".join(self.covered[:3]) + (", ..." if len(self.covered) > 3 else "")
        return (
            f"clearance: {len(self.covered)} collision shapes of the robot ({names}) "
            f"checked in the search as {count} covering spheres, at most "
            f"{1000 * self.tolerance:g} mm beyond their surface (robot.sphere_tolerance); "
            "the final check uses Drake's own geometry (meshes as their convex hulls)"
        )


def collision_geometry(robot, moving, tolerance=None):
    """The :class:`CollisionGeometry` of ``robot`` (``moving``: :func:`moving_bodies`)."""
    if tolerance is None:
        tolerance = getattr(robot, "sphere_tolerance", DEFAULT_TOLERANCE)
    plant, inspector = robot.plant, robot.scene_graph.model_inspector()
    context = plant.CreateDefaultContext()
    out = CollisionGeometry(tolerance=float(tolerance))
    for gid in inspector.GetAllGeometryIds(Role.kProximity):
        body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
        shape, X_BG = inspector.GetShape(gid), inspector.GetPoseInFrame(gid)
        if int(body.index()) not in moving:
            X_WG = plant.EvalBodyPoseInWorld(context, body).multiply(X_BG)
            out.obstacles.append(_obstacle(shape, X_WG, gid, inspector))
            continue
        name = short_name(inspector.GetName(gid))
        centres, radii = shape_spheres(shape, tolerance, f"'{name}'")
        generated = not isinstance(shape, Sphere)
        if generated:
            out.covered.append(name)
        for c, r in zip(X_BG.multiply(centres.T).T, radii):
            out.spheres.append((int(body.index()), c, float(r), gid, generated))
    return out


def _obstacle(shape, X_WG, gid, inspector):
    name = short_name(inspector.GetName(gid))
    if isinstance(shape, Sphere):
        size = np.array([shape.radius()])
        kind = "sphere"
    elif isinstance(shape, Box):
        size = 0.5 * np.array([shape.width(), shape.depth(), shape.height()])
        kind = "box"
    elif isinstance(shape, Cylinder):
        size = np.array([shape.radius(), 0.5 * shape.length()])
        kind = "cylinder"
    else:
        raise ModelError(
            f"obstacle '{name}' is a {type(shape).__name__}; the clearance "
            "check supports box, cylinder and sphere obstacles"
        )
    return (kind, X_WG, size, gid, name)
