"""The via-volumes of a scenario's ``path``, shorthands expanded, each checked by its
volume class; and the reading of a one-of entry (``path[i]``, ``motion_law``,
``environment[i]``): exactly one key set."""

import dataclasses

from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.scenario.shorthands import expand
from drakerelax.volumes import VOLUME_TYPES


def one_of(spec, where):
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
        one_of(entry, f"path[{i}]")  # before a shorthand hides a second key
    volumes = []
    for i, entry in enumerate(expand(spec).path):
        kind, values = one_of(entry, f"path[{i}]")
        try:
            # Each *Spec's fields are its volume class's constructor arguments.
            arguments = {f.name: getattr(values, f.name) for f in dataclasses.fields(values)}
            volumes.append(VOLUME_TYPES[kind](**arguments))
        except DrakeRelaxError as error:
            raise ScenarioError(f"path[{i}].{error}") from None
    if len(volumes) < 2:
        raise ScenarioError(f"path: needs at least 2 via-volumes, got {len(volumes)}")
    return volumes
