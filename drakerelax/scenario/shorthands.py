"""Shorthands of a scenario's path, expanded into the explicit list of volumes.

``cone_arc``: truncated cones every ``step_deg`` on a circle around an isocenter.
:func:`expand` writes the explicit list, which loads again to the same scenario.
"""

import dataclasses
import math

import numpy as np

from drakerelax._validate import unit, vector3
from drakerelax.errors import ScenarioError
from drakerelax.scenario.schema import PathEntry
from drakerelax.volumes.truncated_cone import TruncatedConeSpec


def cone_arc_volumes(arc, where="cone_arc"):
    """The explicit truncated-cone entries of a ``cone_arc`` shorthand."""
    if not arc.step_deg > 0:
        raise ScenarioError(f"{where}.step_deg: must be positive, got {arc.step_deg}")
    if not arc.radius > 0:
        raise ScenarioError(f"{where}.radius: must be positive, got {arc.radius}")
    axis = _unit3(arc.axis, f"{where}.axis")
    zero = np.asarray(arc.zero_direction, float)
    zero = zero - np.dot(zero, axis) * axis
    zero = _unit3(zero, f"{where}.zero_direction (⟂ axis)")
    count = int(round((arc.stop_deg - arc.start_deg) / arc.step_deg)) + 1
    if count < 2:
        raise ScenarioError(f"{where}: start_deg to stop_deg must span at least one step")
    center = np.asarray(arc.isocenter, float)
    x_hint = list(arc.x_hint) if arc.x_hint is not None else axis.tolist()
    entries = []
    for k in range(count):
        angle = math.radians(arc.start_deg + k * arc.step_deg)
        # Rodrigues for a vector ⟂ axis: cos·v + sin·(axis × v).
        direction = math.cos(angle) * zero + math.sin(angle) * np.cross(axis, zero)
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
            path.extend(cone_arc_volumes(entry.cone_arc, f"path[{i}].cone_arc"))
        else:
            path.append(entry)
    return dataclasses.replace(spec, path=path)


def _unit3(v, where):
    return unit(vector3(v, where, ScenarioError), where, ScenarioError)
