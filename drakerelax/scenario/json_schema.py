"""The scenario file format as JSON Schema (draft 2020-12), generated from the schema
dataclasses of :mod:`drakerelax.scenario.schema`.

Editors validate a scenario file against it as they type (``# yaml-language-server:
$schema=scenario.schema.json`` on the file's first line). The walk follows the
dataclasses' fields and type hints, so a new key appears here the moment it is in the
schema; what a type hint cannot say -- the ranges the loader enforces, the names a key
takes, the keys a file must give -- sits in the tables of
:mod:`drakerelax.scenario.json_schema_rules`, one entry per key, each mirroring a check
of the loader. The one-of entries (``path[i]``, ``motion_law``,
``environment[i]``) take exactly one of their keys, as the loader does; the ``cone_arc``
shorthand is one of ``path[i]``'s keys, so files written with it validate.

The schema speaks of one file, not of the robot it names: a ``q_seed`` of the wrong
length, an unknown frame or a ``nodes`` law that is not monotone pass it and are caught
by the loader, with one line naming the key.

This module's own imports are the standard library, PyYAML, the scenario schema and its
rules (which read ``scenario/settings.py`` and ``limits.py``). The schema's dataclasses
come with the volume and motion-law modules, which import Drake, so ``drakerelax
schema`` prints the bundled copy, ``models/scenario.schema.json`` (:func:`schema_text`;
a test keeps the two equal).
"""

import dataclasses
import inspect
import json
import math
import re
import typing

import yaml

from drakerelax.limits import MAX_INTEGER, MAX_MAGNITUDE, MAX_VOLUMES
from drakerelax.scenario import schema
from drakerelax.scenario.json_schema_rules import DESCRIPTIONS, ENUMS, REQUIRED, RULES

DRAFT = "https://json-schema.org/draft/2020-12/schema"

_SCALARS = {
    str: {"type": "string"},
    bool: {"type": "boolean"},
    int: {"type": "integer", "minimum": -MAX_INTEGER, "maximum": MAX_INTEGER},
    float: {"type": "number", "minimum": -MAX_MAGNITUDE, "maximum": MAX_MAGNITUDE},
}
_FIELD_COMMENT = re.compile(r"^\s*(\w+)\s*:[^#]*#:\s*(.+?)\s*$")


def _comments(cls):
    """The ``#:`` comment of each field in ``cls``'s source ({} without a source)."""
    try:
        lines = inspect.getsource(cls).splitlines()
    except (OSError, TypeError):  # a class made by make_dataclass, or no source shipped
        return {}
    return {m.group(1): m.group(2) for m in map(_FIELD_COMMENT.match, lines) if m}


def _default(f):
    """The JSON default of a field, or ``dataclasses.MISSING`` for a mapping default."""
    if f.default is not dataclasses.MISSING:
        value = f.default
    elif f.default_factory is not dataclasses.MISSING:
        value = f.default_factory()
    else:
        return dataclasses.MISSING
    if dataclasses.is_dataclass(value):
        return dataclasses.MISSING
    return value


def _class_doc(hint):
    """The first paragraph of the docstring of the dataclass a field holds, or None."""
    if typing.get_origin(hint) is typing.Union:
        (hint,) = [a for a in typing.get_args(hint) if a is not type(None)]
    if not (dataclasses.is_dataclass(hint) and hint.__doc__):
        return None
    doc = inspect.getdoc(hint)
    if doc.startswith(f"{hint.__name__}("):  # the signature dataclasses writes
        return None
    return " ".join(doc.split("\n\n")[0].split())


def _merge(base, rule):
    out = dict(base)
    for key, value in rule.items():
        if key == "items":
            out["items"] = _merge(out["items"], value)
        else:
            out[key] = value
    if "exclusiveMinimum" in out and out.get("minimum", -math.inf) < out["exclusiveMinimum"]:
        out.pop("minimum", None)  # the tighter bound alone
    return out


class _Builder:
    def __init__(self):
        self.defs = {}

    def type_schema(self, tp):
        origin = typing.get_origin(tp)
        if origin is typing.Union:  # Optional[X] (X first: a key's rule applies to it)
            args = typing.get_args(tp)
            options = [self.type_schema(a) for a in args if a is not type(None)]
            return {"anyOf": options + ([{"type": "null"}] if type(None) in args else [])}
        if origin is list:
            (item,) = typing.get_args(tp)
            return {"type": "array", "items": self.type_schema(item), "maxItems": MAX_VOLUMES}
        if origin is dict:  # {name: value}, string keys as YAML mappings have them
            _, value = typing.get_args(tp)
            return {"type": "object", "additionalProperties": self.type_schema(value)}
        if dataclasses.is_dataclass(tp):
            return {"$ref": f"#/$defs/{self.define(tp)}"}
        return dict(_SCALARS[tp])

    def field_schema(self, cls, f, hint, comments):
        key = f"{cls.__name__}.{f.name}"
        rule = dict(RULES.get(key, {}))
        if key in ENUMS:
            rule["enum"] = list(ENUMS[key])
        out = self.type_schema(hint)
        if rule:
            if "anyOf" in out:  # Optional[X]: the rule is X's
                out["anyOf"][0] = _merge(out["anyOf"][0], rule)
            else:
                out = _merge(out, rule)
        description = DESCRIPTIONS.get(key) or comments.get(f.name) or _class_doc(hint)
        head = {"description": description} if description else {}
        default = _default(f)
        # A required key's default is the loader's "not given", not a value to suggest.
        if default is not dataclasses.MISSING and f.name not in REQUIRED.get(cls.__name__, ()):
            head["default"] = default
        return {**head, **out}

    def define(self, cls):
        name = cls.__name__
        if name not in self.defs:
            self.defs[name] = None  # a placeholder while its fields are walked
            self.defs[name] = self.object_schema(cls)
        return name

    def object_schema(self, cls, root=False):
        hints = typing.get_type_hints(cls)
        comments = _comments(cls)
        fields = dataclasses.fields(cls)
        out = {"type": "object"}
        doc = _class_doc(cls)
        if doc:
            out["description"] = doc
        out["properties"] = {
            f.name: self.field_schema(cls, f, hints[f.name], comments) for f in fields
        }
        if root:
            out["patternProperties"] = {"^_": {}}  # root keys starting with _ are ignored
        out["additionalProperties"] = False
        if cls.__name__ in REQUIRED:
            out["required"] = list(REQUIRED[cls.__name__])
        if cls is schema.RobotSpec:  # a tool frame of the model, or robot.tool's
            out["anyOf"] = [{"required": ["tool_frame"]}, {"required": ["tool"]}]
        if cls in (schema.PathEntry, schema.MotionLawSpec, schema.ObstacleEntry):
            # Exactly one key set (not null): the loader's "set exactly one of ...".
            out["oneOf"] = [_one_key(f.name) for f in fields]
        return out


def scenario_json_schema():
    """The scenario file format as a JSON Schema (draft 2020-12) document.

    Returns
    -------
    dict
        ``$schema``, ``title``, the root ``ScenarioSpec`` object and ``$defs``, one
        definition per dataclass of the schema (``RobotSpec``, ``PathEntry``,
        ``TruncatedConeSpec`` ...).
    """
    builder = _Builder()
    root = builder.object_schema(schema.ScenarioSpec, root=True)
    # At least 2 via-volumes: 2 entries, or one shorthand (it expands to 2 or more).
    root["properties"]["path"]["anyOf"] = [
        {"minItems": 2},
        {"contains": {"anyOf": [_one_key(k) for k in schema.SHORTHANDS]}},
    ]
    return {
        "$schema": DRAFT,
        "title": "drakerelax scenario",
        "description": (
            "A drakerelax scenario file (YAML): robot, via-volumes, motion law, cost and "
            "search settings. Lengths in m, angles in degrees where the key ends in _deg "
            "(rad elsewhere), times in s. See docs/scenario.md."
        ),
        **root,
        "$defs": builder.defs,
    }


def _one_key(key):
    """The schema of a mapping whose ``key`` is set (not null)."""
    return {"required": [key], "properties": {key: {"type": "object"}}}


def schema_text():
    """The schema as the JSON text bundled as ``models/scenario.schema.json`` (which
    ``drakerelax schema`` prints): ``python -m drakerelax.scenario.json_schema
    > models/scenario.schema.json`` writes it again after a change of the schema."""
    return json.dumps(scenario_json_schema(), indent=1, ensure_ascii=False) + "\n"


class _Yaml12Loader(yaml.SafeLoader):
    """PyYAML's safe loader reading ``1e-3`` as a number, as YAML 1.2 (and the scenario
    loader, and editors) do; PyYAML's YAML 1.1 reads it as a string."""


_Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(\d+(\.\d*)?|\.\d+)[eE][-+]?\d+$"),
    list("-+0123456789."),
)


def read_document(text):
    """A scenario file's YAML as plain data to validate against the schema (numbers read
    as YAML 1.2 reads them; aliases and merge keys applied)."""
    return yaml.load(text, Loader=_Yaml12Loader)  # noqa: S506 - a SafeLoader subclass


if __name__ == "__main__":
    import sys

    sys.stdout.write(schema_text())
