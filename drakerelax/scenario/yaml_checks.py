"""Reading scenario YAML, once: the file is checked as bytes (size, encoding, NUL),
composed into YAML nodes by PyYAML's safe C parser, and those nodes are read straight
into the schema dataclasses, so that every problem is one line naming the key
(``path[3].truncated_cone.apex: expected 3 numbers``), which neither PyYAML's nor
Drake's own messages do.

What a file may hold: one document of plain mappings, lists and scalars in UTF-8.
Refused, each with one line: syntax errors (a tab in the indentation, say), several
documents, any YAML tag beyond the plain types (``!!python/...``, ``!custom``: no tag
ever constructs anything), duplicate keys, non-string keys, numbers that are not finite
or beyond :data:`~drakerelax.limits.MAX_MAGNITUDE`, NUL characters, other encodings,
files over :data:`~drakerelax.limits.MAX_SCENARIO_BYTES`, and documents whose aliases
expand past :data:`~drakerelax.limits.MAX_YAML_NODES` nodes. Aliases and merge keys
(``<<: *defaults``) work; root keys starting with ``_`` are ignored (a place for
anchors), as in Drake's ``yaml_load``.
"""

import dataclasses
import math
import re
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed

from drakerelax.errors import ScenarioError
from drakerelax.limits import (
    MAX_INTEGER,
    MAX_MAGNITUDE,
    MAX_SCENARIO_BYTES,
    MAX_VOLUMES,
    MAX_YAML_NODES,
    one_line,
    quote,
)
from drakerelax.scenario.schema import ScenarioSpec

_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_TAG = "tag:yaml.org,2002:"
_SCALAR_TAGS = {
    float: (_TAG + "int", _TAG + "float"),
    int: (_TAG + "int",),
    str: (_TAG + "str",),
    bool: (_TAG + "bool",),
}
#: Standard tags a plain scalar may resolve to (a date, say): a wrong type, not a tag.
_IMPLICIT_TAGS = {_TAG + t for t in ("int", "float", "str", "bool", "null", "timestamp")}
#: Lists longer than this are refused before their items are read (the longest a
#: scenario needs is the path, or a law's node values).
_MAX_LIST = MAX_VOLUMES
_NUMBER = re.compile(r"[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?")
_PLAIN_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,60}")
_BOMS = {
    b"\x00\x00\xfe\xff": "UTF-32",
    b"\xff\xfe\x00\x00": "UTF-32",
    b"\xfe\xff": "UTF-16",
    b"\xff\xfe": "UTF-16",
}


def _type_name(tp):
    origin = typing.get_origin(tp)
    if origin is list:
        return f"a list of {_type_name(typing.get_args(tp)[0])}s"
    if origin is dict:
        return "a mapping"
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    return {float: "number", int: "integer", str: "string", bool: "boolean"}.get(tp, str(tp))


def _key_text(key):
    """A key as a message shows it: plain names as they are, anything else quoted."""
    return key if _PLAIN_KEY.fullmatch(key) else quote(key, 60)


def _join(where, key):
    key = _key_text(key)
    return f"{where}.{key}" if where else key


def _shown(node):
    """A node's value as a message quotes it: the scalar's text, or its kind."""
    if isinstance(node, yaml.ScalarNode):
        return quote(node.value)
    return "a list" if isinstance(node, yaml.SequenceNode) else "a mapping"


class _Reader:
    """Reads composed YAML nodes into schema dataclasses, checking as it goes."""

    def __init__(self, source):
        self.source = source
        self.visited = 0
        self.scalars = yaml.constructor.SafeConstructor()
        self.flattened = {}

    def read(self, tp, node, where):
        self.visited += 1
        if self.visited > MAX_YAML_NODES:
            raise ScenarioError(
                f"{self.source}: more than {MAX_YAML_NODES:,} YAML nodes with aliases expanded"
            )
        tag = node.tag
        if not tag.startswith(_TAG) or tag[len(_TAG) :] not in (
            "str", "int", "float", "bool", "null", "seq", "map", "timestamp"
        ):  # fmt: skip
            raise ScenarioError(
                f"{where or self.source}: YAML tag {quote(tag, 60)} is not allowed "
                "(plain mappings, lists and scalars only)"
            )
        origin = typing.get_origin(tp)
        if origin is typing.Union:
            (inner,) = [a for a in typing.get_args(tp) if a is not type(None)]
            if isinstance(node, yaml.ScalarNode) and tag == _TAG + "null":
                return None
            return self.read(inner, node, where)
        if dataclasses.is_dataclass(tp):
            return self._mapping(tp, node, where)
        if origin is dict:  # {name: value}: any string keys (robot.packages, xacro_args)
            if not isinstance(node, yaml.MappingNode):
                raise ScenarioError(f"{where}: expected a mapping, got {_shown(node)}")
            _, item = typing.get_args(tp)
            out = {}
            for key, value in self._pairs(node, where).items():
                if (
                    item is str
                    and isinstance(value, yaml.ScalarNode)
                    and value.tag in (_TAG + t for t in ("str", "int", "float", "bool"))
                ):
                    out[key] = value.value  # the text as written: xacro reads text
                else:
                    out[key] = self.read(item, value, _join(where, key))
            return out
        if origin is list:
            if not isinstance(node, yaml.SequenceNode):
                raise ScenarioError(f"{where}: expected {_type_name(tp)}, got {_shown(node)}")
            if len(node.value) > _MAX_LIST:
                raise ScenarioError(
                    f"{where}: {len(node.value):,} entries; at most {_MAX_LIST:,} are allowed"
                )
            (item,) = typing.get_args(tp)
            return [self.read(item, value, f"{where}[{k}]") for k, value in enumerate(node.value)]
        return self._scalar(tp, node, where)

    def _mapping(self, tp, node, where, root=False):
        if not isinstance(node, yaml.MappingNode):
            raise ScenarioError(f"{where or self.source}: expected a mapping, got {_shown(node)}")
        pairs = self._pairs(node, where)
        fields = {f.name: f for f in dataclasses.fields(tp)}
        hints = typing.get_type_hints(tp)
        values = {}
        for key, value_node in pairs.items():
            if root and key.startswith("_"):
                continue  # a place for anchors and templates, as Drake's yaml_load has it
            if key not in fields:
                raise ScenarioError(
                    f"{_join(where, key)}: unknown key (known: {', '.join(fields)})"
                )
            values[key] = self.read(hints[key], value_node, _join(where, key))
        return tp(**values)

    def _pairs(self, node, where):
        """The key → value-node pairs of a mapping node, merge keys applied (explicit keys
        win), after checking that its own keys are distinct strings."""
        at = where or self.source
        if id(node) not in self.flattened:  # an alias's target is checked once
            seen = set()
            for key_node, _ in node.value:
                if isinstance(key_node, yaml.ScalarNode) and key_node.tag == _TAG + "merge":
                    continue
                if not (isinstance(key_node, yaml.ScalarNode) and key_node.tag == _TAG + "str"):
                    raise ScenarioError(f"{at}: keys must be strings, got {_shown(key_node)}")
                if key_node.value in seen:
                    raise ScenarioError(f"{_join(where, key_node.value)}: duplicate key")
                seen.add(key_node.value)
            try:
                self.scalars.flatten_mapping(node)  # <<: *defaults
            except (yaml.YAMLError, RecursionError) as error:
                problem = _problem(error) if isinstance(error, yaml.YAMLError) else "recursive"
                raise ScenarioError(f"{at}: merge key: {problem}") from None
            self.flattened[id(node)] = node
        pairs = {}
        for key_node, value_node in node.value:
            if not (isinstance(key_node, yaml.ScalarNode) and key_node.tag == _TAG + "str"):
                raise ScenarioError(f"{at}: keys must be strings, got {_shown(key_node)}")
            pairs[key_node.value] = value_node  # a merged key first, the explicit one last
            self.visited += 1
        return pairs

    def _scalar(self, tp, node, where):
        if tp is float and _is_plain_number(node):
            node = yaml.ScalarNode(_TAG + "float", node.value)  # 1e-3: a number in YAML 1.2
        if not isinstance(node, yaml.ScalarNode) or node.tag not in _SCALAR_TAGS[tp]:
            raise ScenarioError(f"{where}: expected a {_type_name(tp)}, got {_shown(node)}")
        if tp is str:
            # Names go into files and robot programs: printable, no line break. A file
            # path (``model``) is checked where it is opened.
            if not node.value.isprintable() and not where.endswith("model"):
                raise ScenarioError(
                    f"{where}: {quote(node.value)} holds a line break or a control character"
                )
            return node.value
        try:
            value = self.scalars.construct_object(node)
        except (ValueError, OverflowError, yaml.YAMLError):  # e.g. an int of 10⁵ digits
            raise ScenarioError(f"{where}: {quote(node.value)} is not a usable number") from None
        if tp is bool:
            return bool(value)
        if tp is int:
            if abs(value) > MAX_INTEGER:
                raise ScenarioError(f"{where}: must be within ±2⁵³, got {quote(node.value)}")
            return int(value)
        try:
            value = float(value)
        except OverflowError:
            value = math.inf
        if not math.isfinite(value):
            raise ScenarioError(f"{where}: must be a finite number, got {quote(node.value)}")
        if abs(value) > MAX_MAGNITUDE:
            raise ScenarioError(
                f"{where}: must be within ±{MAX_MAGNITUDE:g}, got {quote(node.value)}"
            )
        return value


def _is_plain_number(node):
    """An unquoted scalar that YAML 1.1 reads as a string but 1.2 as a number (``1e-3``)."""
    return (
        isinstance(node, yaml.ScalarNode)
        and node.tag == _TAG + "str"
        and not node.style  # plain: None (Python parser) or "" (C parser)
        and _NUMBER.fullmatch(node.value) is not None
    )


def _problem(error):
    """A PyYAML error as one short phrase with its line and column."""
    problem = getattr(error, "problem", None) or str(error)
    mark = getattr(error, "problem_mark", None)
    at = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
    return one_line(problem, 150) + at


def _decode(data, where):
    """The text of a scenario file given as bytes: UTF-8 (a BOM allowed), no NUL."""
    for bom, name in _BOMS.items():
        if data.startswith(bom):
            raise ScenarioError(f"{where}: the file is {name}-encoded; save it as UTF-8")
    if b"\x00" in data:
        offset = data.index(b"\x00")
        raise ScenarioError(f"{where}: contains a NUL byte at offset {offset} (not UTF-8 text)")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise ScenarioError(
            f"{where}: not UTF-8 text (invalid byte at offset {error.start})"
        ) from None


def load_spec(path, bad_sweep_values=None):
    """Read a scenario file into a :class:`ScenarioSpec` (schema checks only);
    ``bad_sweep_values`` as for :func:`parse_spec`."""
    path = Path(path)
    where = quote(str(path))[1:-1] if len(str(path)) <= 200 else quote(str(path))
    try:
        if not path.is_file():
            raise ScenarioError(f"scenario file not found: {where}")
        size = path.stat().st_size
        if size > MAX_SCENARIO_BYTES:
            raise ScenarioError(
                f"{where}: {size:,} bytes; scenario files are limited to "
                f"{MAX_SCENARIO_BYTES:,} bytes"
            )
        with open(path, "rb") as stream:
            data = stream.read(MAX_SCENARIO_BYTES + 1)
    except OSError as error:
        raise ScenarioError(f"{where}: cannot read: {error.strerror or error}") from None
    return parse_spec(data, where=where, bad_sweep_values=bad_sweep_values)


def parse_spec(text, where="scenario", bad_sweep_values=None):
    """Read scenario YAML (``str``, or ``bytes`` in UTF-8) into a :class:`ScenarioSpec`.

    With a list ``bad_sweep_values``, an entry of ``sweep.values`` (``vectors``) that is
    not a number (a list of numbers) is left out of the sweep and appended to that list
    as ``(key, value text, message)``, so a batch runs the good values beside one error
    row per bad one.

    Raises
    ------
    ScenarioError
        With one line naming the key (or the file, line and column) at fault.
    """
    where = one_line(where, 200)
    if len(text) > MAX_SCENARIO_BYTES:
        raise ScenarioError(
            f"{where}: longer than {MAX_SCENARIO_BYTES:,} bytes, the limit of a scenario"
        )
    if isinstance(text, (bytes, bytearray)):
        text = _decode(bytes(text), where)
    elif "\x00" in text:
        raise ScenarioError(f"{where}: contains a NUL character at offset {text.index(chr(0))}")
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
    except yaml.YAMLError as error:
        raise ScenarioError(f"{where}: not valid YAML: {_problem(error)}") from None
    finally:
        loader.dispose()
    if node is None or (isinstance(node, yaml.ScalarNode) and node.tag == _TAG + "null"):
        raise ScenarioError(f"{where}: the file is empty")
    if expanded_size(node) > MAX_YAML_NODES:
        raise ScenarioError(
            f"{where}: more than {MAX_YAML_NODES:,} YAML nodes with aliases expanded "
            "(or an alias inside its own anchor)"
        )
    if node.tag != _TAG + "map":
        raise ScenarioError(
            f"{where}: expected a mapping of scenario keys, got {_shown(node)} "
            f"(YAML tag {quote(node.tag, 60)})"
        )
    if bad_sweep_values is not None:
        _drop_bad_sweep_values(node, where, bad_sweep_values)
    return _Reader(where)._mapping(ScenarioSpec, node, "", root=True)


def _drop_bad_sweep_values(root, where, bad):
    """Take the unreadable entries out of the root's ``sweep.values`` / ``vectors``
    (all of them stay when none is readable: the file's own error then says why)."""
    sweep = next((v for k, v in root.value if getattr(k, "value", None) == "sweep"), None)
    if not isinstance(sweep, yaml.MappingNode):
        return
    for key_node, items in sweep.value:
        kind = getattr(key_node, "value", None)
        if kind not in ("values", "vectors") or not isinstance(items, yaml.SequenceNode):
            continue
        tp = float if kind == "values" else list[float]
        kept, dropped = [], []
        for k, item in enumerate(items.value[:_MAX_LIST]):
            try:
                _Reader(where).read(tp, item, f"sweep.{kind}[{k}]")
                kept.append(item)
            except ScenarioError as error:
                text = item.value if isinstance(item, yaml.ScalarNode) else "[...]"
                dropped.append((kind, one_line(text, 40), str(error)))
        if kept and dropped:
            items.value = kept
            bad.extend(dropped)


def expanded_size(root):
    """How many nodes the document has with every alias expanded, counted on the
    composed graph (each distinct node once, its size reused wherever an alias points
    at it), so an alias bomb is measured in time proportional to the file, not to its
    expansion. A node that contains itself counts as unbounded."""
    size, stack, open_ = {}, [(root, False)], set()
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            open_.discard(key)
            children = _children(node)
            size[key] = min(1 + sum(size[id(c)] for c in children), MAX_YAML_NODES + 1)
            continue
        if key in size:
            continue
        if key in open_:
            return MAX_YAML_NODES + 1  # recursive: an alias inside its own anchor
        open_.add(key)
        stack.append((node, True))
        stack.extend((child, False) for child in _children(node) if id(child) not in size)
    return size[id(root)]


def _children(node):
    if isinstance(node, yaml.SequenceNode):
        return node.value
    if isinstance(node, yaml.MappingNode):
        return [item for pair in node.value for item in pair]
    return ()


def dump_spec(spec):
    """The scenario as YAML (loadable again)."""
    return yaml_dump_typed(spec)
