"""A batch file's ``sweep``: one scenario per value of a dotted key of the schema."""

import copy
import dataclasses
import re
import typing

from drakerelax.errors import ScenarioError
from drakerelax.limits import quote

#: At most this many sweep values per file.
MAX_SWEEP_VALUES = 1000

_KEY_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")


def _sweep_target(spec, key):
    """The dataclass holding the field that ``key`` names, the field's name, its type."""
    node, parts = spec, key.split(".") if key else [""]
    for depth, part in enumerate(parts):
        match = _KEY_PART.fullmatch(part)
        if match is None:
            raise ScenarioError(f"sweep.key: {quote(key)} is not a dotted key (a.b[0].c)")
        name, indices = match.group(1), [int(i) for i in re.findall(r"\d+", match.group(2))]
        if not dataclasses.is_dataclass(node) or name not in {
            f.name for f in dataclasses.fields(node)
        }:
            where = ".".join(parts[:depth]) or "the scenario"
            raise ScenarioError(f"sweep.key: {quote(key)}: {where} has no key '{name}'")
        if depth == len(parts) - 1 and not indices:
            hint = typing.get_type_hints(type(node))[name]
            return node, name, hint
        node = getattr(node, name)
        for i in indices:
            if not isinstance(node, list) or i >= len(node):
                raise ScenarioError(f"sweep.key: {quote(key)}: no entry [{i}] in {name}")
            node = node[i]
        if node is None:
            raise ScenarioError(f"sweep.key: {quote(key)}: {part} is not set in this file")
    raise ScenarioError(f"sweep.key: {quote(key)} names a list entry, not a value")


def check_sweep(spec, whole_numbers=True):
    """``sweep`` checked: the key names a number (``values``) or a list of numbers
    (``vectors``) of this file; the spec or None. ``whole_numbers=False`` leaves the
    check that an integer key gets whole numbers to the caller, value by value."""
    sweep = spec.sweep
    if sweep is None:
        return None
    if not sweep.key:
        raise ScenarioError("sweep.key: missing (e.g. motion_law.trapezoidal.duration)")
    _, name, hint = _sweep_target(spec, sweep.key)
    if typing.get_origin(hint) is typing.Union:  # Optional[X]: X
        hint = next(a for a in typing.get_args(hint) if a is not type(None))
    vector = typing.get_origin(hint) is list
    given = sweep.vectors if vector else sweep.values
    other = "values" if vector else "vectors"
    if (sweep.vectors if not vector else sweep.values) or not given:
        raise ScenarioError(
            f"sweep.{'vectors' if vector else 'values'}: needed for {sweep.key} "
            f"({'a list' if vector else 'a number'}; leave sweep.{other} out)"
        )
    if hint not in (float, int) and not vector:
        raise ScenarioError(f"sweep.key: {sweep.key} is not a number or a list of numbers")
    if len(given) > MAX_SWEEP_VALUES:
        raise ScenarioError(f"sweep: {len(given)} values; at most {MAX_SWEEP_VALUES} are allowed")
    if whole_numbers and hint is int and any(v != int(v) for v in given):
        raise ScenarioError(f"sweep.values: {sweep.key} takes whole numbers")
    return sweep


def sweep_variants(spec, errors=None):
    """The scenarios of a file's ``sweep``: ``[(label, spec), ...]``, one per value, each
    without the sweep; ``[(None, spec)]`` for a file without one. With a list
    ``errors``, a value that the key cannot take is appended there as ``(label,
    message)`` instead of failing the whole sweep."""
    sweep = check_sweep(spec, whole_numbers=errors is None)
    if sweep is None:
        return [(None, spec)]
    variants = []
    for value in sweep.vectors or sweep.values:
        variant = copy.deepcopy(spec)
        variant.sweep = None
        node, name, hint = _sweep_target(variant, sweep.key)
        if hint is int and not isinstance(value, list) and value != int(value):
            errors.append(
                (f"{sweep.key}={value:g}", f"sweep.values: {sweep.key} takes whole numbers")
            )
            continue
        if isinstance(value, list):
            value = [float(v) for v in value]
            text = "[" + ",".join(f"{v:g}" for v in value) + "]"
        else:
            value = int(value) if hint is int else float(value)
            text = f"{value:g}"
        setattr(node, name, value)
        variants.append((f"{sweep.key}={text}", variant))
    return variants
