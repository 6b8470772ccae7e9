"""Shorthands of a scenario's path, expanded into the explicit list of volumes.

``cone_arc``: truncated cones every ``step_deg`` on a circle around an isocenter.
:func:`expand` writes the explicit list, which loads again to the same scenario.
"""

import dataclasses
import math

import numpy as np

from drakerelax.errors import ScenarioError, positive, unit, vector3
from drakerelax.limits import MAX_VOLUMES
from drakerelax.scenario.schema import PathEntry
from drakerelax.volumes.truncated_cone import TruncatedConeSpec


def cone_arc_volumes(arc, where="cone_arc", available=MAX_VOLUMES):
    """The explicit truncated-cone entries of a ``cone_arc`` shorthand.

    ``available`` is how many more volumes the path may hold; the count is checked
    against it before anything is expanded.
    """
    for key in ("start_deg", "stop_deg"):
        value = getattr(arc, key)
        if not math.isfinite(value):
            raise ScenarioError(f"{where}.{key}: must be a finite number, got {value}")
    positive(arc.step_deg, f"{where}.step_deg", ScenarioError)
    positive(arc.radius, f"{where}.radius", ScenarioError)
    span = (arc.stop_deg - arc.start_deg) / arc.step_deg
    if not span < available:
        raise ScenarioError(
            f"{where}: (stop_deg - start_deg) / step_deg = {span:.4g} steps, with the rest "
            f"of the path more than the {MAX_VOLUMES:,} via-volumes a path may hold"
        )
    count = int(round(span)) + 1
    if count < 2:
        raise ScenarioError(f"{where}: start_deg to stop_deg must span at least one step")
    center = vector3(arc.isocenter, f"{where}.isocenter", ScenarioError)
    axis = _unit3(arc.axis, f"{where}.axis")
    zero = vector3(arc.zero_direction, f"{where}.zero_direction", ScenarioError)
    zero = zero - np.dot(zero, axis) * axis
    zero = _unit3(zero, f"{where}.zero_direction (⟂ axis)")
    if arc.x_hint is not None:
        vector3(arc.x_hint, f"{where}.x_hint", ScenarioError)
    x_hint = list(arc.x_hint) if arc.x_hint is not None else axis.tolist()
    normal = np.cross(axis, zero)
    entries = []
    for k in range(count):
        angle = math.radians(arc.start_deg + k * arc.step_deg)
        # Rodrigues for a vector ⟂ axis: cos·v + sin·(axis × v).
        direction = math.cos(angle) * zero + math.sin(angle) * normal
        nominal = center + arc.radius * direction
        entries.append(
            PathEntry(
                truncated_cone=TruncatedConeSpec(
                    apex=[float(v) for v in center],
                    nominal=[float(v) for v in nominal],
                    distance_tolerance=arc.distance_tolerance,
                    angle_tolerance_deg=arc.angle_tolerance_deg,
                    x_hint=x_hint,
                    roll_tolerance_deg=arc.roll_tolerance_deg,
                )
            )
        )
    return entries


def expand(spec):
    """A copy of ``spec`` with every shorthand written out as the explicit list."""
    path = []
    for i, entry in enumerate(spec.path):
        if entry.cone_arc is not None:
            available = MAX_VOLUMES - len(path) - (len(spec.path) - i - 1)
            path.extend(cone_arc_volumes(entry.cone_arc, f"path[{i}].cone_arc", available))
        else:
            path.append(entry)
    if len(path) > MAX_VOLUMES:
        raise ScenarioError(f"path: {len(path):,} via-volumes; at most {MAX_VOLUMES:,} are allowed")
    return dataclasses.replace(spec, path=path)


def _unit3(v, where):
    return unit(vector3(v, where, ScenarioError), where, ScenarioError)
