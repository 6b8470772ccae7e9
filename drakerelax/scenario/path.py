"""The path and the motion law from the schema values: one-of entries checked, shorthands
expanded, each volume and the law built by its registered type."""

import dataclasses

from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.motion import MOTION_LAW_TYPES
from drakerelax.scenario.shorthands import expand
from drakerelax.volumes import VOLUME_TYPES


def _one_of(spec, where):
    chosen = [f.name for f in dataclasses.fields(spec) if getattr(spec, f.name) is not None]
    if len(chosen) != 1:
        names = ", ".join(f.name for f in dataclasses.fields(spec))
        raise ScenarioError(
            f"{where}: set exactly one of {names}"
            + (f" (got {', '.join(chosen)})" if chosen else "")
        )
    return chosen[0], getattr(spec, chosen[0])


def build_volumes(spec):
    for i, entry in enumerate(spec.path):
        _one_of(entry, f"path[{i}]")  # before a shorthand hides a second key
    volumes = []
    for i, entry in enumerate(expand(spec).path):
        kind, values = _one_of(entry, f"path[{i}]")
        try:
            # Each *Spec's fields are its volume class's constructor arguments.
            arguments = {f.name: getattr(values, f.name) for f in dataclasses.fields(values)}
            volumes.append(VOLUME_TYPES[kind](**arguments))
        except DrakeRelaxError as error:
            raise ScenarioError(f"path[{i}].{error}") from None
    if len(volumes) < 2:
        raise ScenarioError(f"path: needs at least 2 via-volumes, got {len(volumes)}")
    return volumes


def build_motion_law(spec):
    kind, values = _one_of(spec.motion_law, "motion_law")
    try:
        # An s_curve law comes unbound: the evaluator gives it the nominal path length.
        return MOTION_LAW_TYPES[kind].from_spec(values)
    except DrakeRelaxError as error:
        raise ScenarioError(str(error)) from None
