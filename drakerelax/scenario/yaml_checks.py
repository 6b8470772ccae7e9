"""Reading scenario YAML: the raw document is walked against the schema dataclasses so
that an unknown key or a wrong type is reported as one line naming the key
(``path[3].truncated_cone.apex: expected 3 numbers``), which Drake's own messages do
not do; then Drake's ``yaml_load_typed`` loads it into them.
"""

import dataclasses
import typing
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed, yaml_load, yaml_load_typed

from drakerelax.errors import ScenarioError
from drakerelax.scenario.schema import ScenarioSpec


def _type_name(tp):
    origin = typing.get_origin(tp)
    if origin is list:
        return f"a list of {_type_name(typing.get_args(tp)[0])}s"
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    return {float: "number", int: "integer", str: "string", bool: "boolean"}.get(tp, str(tp))


def _check_node(tp, node, where):
    """Raise ScenarioError naming ``where`` if ``node`` does not fit type ``tp``."""
    origin = typing.get_origin(tp)
    if origin is typing.Union:
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if node is None:
            return
        return _check_node(args[0], node, where)
    if dataclasses.is_dataclass(tp):
        if not isinstance(node, dict):
            raise ScenarioError(f"{where}: expected a mapping, got {node!r}")
        fields = {f.name: f for f in dataclasses.fields(tp)}
        for key in node:
            if key not in fields:
                raise ScenarioError(
                    f"{_join(where, key)}: unknown key (known: {', '.join(fields)})"
                )
        hints = typing.get_type_hints(tp)
        for key, value in node.items():
            _check_node(hints[key], value, _join(where, key))
        return
    if origin is list:
        if not isinstance(node, list):
            raise ScenarioError(f"{where}: expected {_type_name(tp)}, got {node!r}")
        (item,) = typing.get_args(tp)
        for k, value in enumerate(node):
            _check_node(item, value, f"{where}[{k}]")
        return
    ok = {
        float: lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
        int: lambda v: isinstance(v, int) and not isinstance(v, bool),
        str: lambda v: isinstance(v, str),
        bool: lambda v: isinstance(v, bool),
    }[tp](node)
    if not ok:
        raise ScenarioError(f"{where}: expected a {_type_name(tp)}, got {node!r}")


def _join(where, key):
    return f"{where}.{key}" if where else key


def load_spec(path):
    """Read a scenario file into a :class:`ScenarioSpec` (schema checks only)."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"scenario file not found: {path}")
    text = path.read_text()
    return parse_spec(text, where=str(path))


def parse_spec(text, where="scenario"):
    try:
        raw = yaml_load(data=text)
    except RuntimeError as error:
        raise ScenarioError(f"{where}: not valid YAML: {str(error).splitlines()[0]}") from None
    if raw is None:
        raise ScenarioError(f"{where}: the file is empty")
    _check_node(ScenarioSpec, raw, "")
    try:
        return yaml_load_typed(schema=ScenarioSpec, data=text)
    except (RuntimeError, ValueError, TypeError) as error:
        raise ScenarioError(f"{where}: {str(error).splitlines()[0]}") from None


def dump_spec(spec):
    """The scenario as YAML (loadable again)."""
    return yaml_dump_typed(spec)
