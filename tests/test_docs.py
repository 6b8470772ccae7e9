"""The project's reference documentation and the scenario JSON Schema against the code.

* Every field of the scenario dataclasses, with its key path, has its row in its
  section of docs/scenario.md (the reference cannot drift from the schema).
* Every bundled scenario validates against ``scenario_json_schema()``; files with a
  misspelled key, a wrong type, a value out of range, two kinds in one entry or a
  missing key fail it -- and fail the real loader too, so the schema says what the
  loader does.
* Every key that ``Result.save`` writes into summary.json (from a small real run with a
  law search, an obstacle and an approach/retract program), and every key of
  via_points.json, is documented in docs/outputs.md.
"""

import ast
import dataclasses
import importlib
import inspect
import json
import pkgutil
import re
import typing
from pathlib import Path

import numpy as np
import pytest
import yaml

from drakerelax.scenario import json_schema, json_schema_rules, schema

jsonschema = pytest.importorskip("jsonschema")

DOCS = Path(__file__).resolve().parent.parent / "docs"
#: A section heading: a backticked key path, or "Top-level keys" (the root's fields).
_HEADING = re.compile(r"^#+\s+(?:`([^`]+)`|(Top-level keys))\s*$")


def _sections(path):
    """{key path: its section's text} of the headings written as a backticked key path
    (``## `robot.base_region` ``; "Top-level keys" is the root, key ""); the text runs to
    the next such heading."""
    sections, current = {}, None
    for line in path.read_text(encoding="utf-8").splitlines():
        m = _HEADING.match(line)
        if m:
            current = m.group(1) or ""
            sections[current] = ""
        elif current is not None:
            sections[current] += line + "\n"
    return sections


def _inner(hint):
    """(the dataclass a field holds or None, whether it is a list of them)."""
    if typing.get_origin(hint) is typing.Union:  # Optional[X]: X
        hint = next(a for a in typing.get_args(hint) if a is not type(None))
    if typing.get_origin(hint) is list:
        (item,) = typing.get_args(hint)
        return (item if dataclasses.is_dataclass(item) else None), True
    return (hint if dataclasses.is_dataclass(hint) else None), False


def schema_fields(cls=schema.ScenarioSpec, path=""):
    """(section key path, field name) of every field of the schema, recursively: the
    top level's fields under "", a list's items under ``key[i]``."""
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        yield path, f.name
        inner, is_list = _inner(hints[f.name])
        if inner is not None:
            child = f"{path}.{f.name}" if path else f.name
            yield from schema_fields(inner, child + ("[i]" if is_list else ""))


def test_every_schema_field_has_its_row_in_scenario_md():
    sections = _sections(DOCS / "scenario.md")
    missing = []
    for section, name in schema_fields():
        text = sections.get(section)
        if text is None or not re.search(rf"^\|\s*`{re.escape(name)}`\s*\|", text, re.M):
            missing.append(f"{section}: {name}")
    assert not missing, f"docs/scenario.md lacks rows for {missing}"
    # Not a vacuous walk: the nested sections are reached.
    walked = set(schema_fields())
    assert ("path[i].truncated_cone", "angle_tolerance_deg") in walked
    assert ("optimizer.minimax", "fd_step") in walked
    assert ("environment[i].cylinder", "length") in walked


def test_scenario_md_states_the_tolerances_and_limits():
    from drakerelax import limits
    from drakerelax.check.clearance import TOL_M as CLEARANCE_TOL_M
    from drakerelax.volumes import TOL_M, TOL_RAD

    text = (DOCS / "scenario.md").read_text(encoding="utf-8")
    for value, written in ((TOL_M, "1e-5 m"), (TOL_RAD, "1e-4 rad"), (CLEARANCE_TOL_M, "1e-5 m")):
        assert value == float(written.split()[0]) and written in text
    for name in ("MAX_SCENARIO_BYTES", "MAX_YAML_NODES", "MAX_VOLUMES", "MAX_SAMPLES"):
        assert f"`{name}`" in text and f"{getattr(limits, name):,}" in text


# -- the JSON Schema -------------------------------------------------------------------


@pytest.fixture(scope="module")
def validator():
    document = json_schema.scenario_json_schema()
    jsonschema.Draft202012Validator.check_schema(document)
    return jsonschema.Draft202012Validator(document)


def _bundled():
    from drakerelax.robot import models_dir

    found = sorted((models_dir() / "scenarios").glob("*.yaml"))
    top = Path(__file__).resolve().parent.parent / "models" / "scenarios"
    found += sorted(p for p in top.glob("*.yaml") if p.name not in {f.name for f in found})
    assert found, "no bundled scenarios found"
    return found


@pytest.mark.parametrize("path", _bundled(), ids=lambda p: p.stem)
def test_bundled_scenarios_validate(validator, path):
    errors = [e.message for e in validator.iter_errors(json_schema.read_document(path.read_text()))]
    assert not errors, f"{path.name}: {errors[:3]}"


def _doc_examples():
    """The complete scenarios among docs/scenario.md's YAML blocks."""
    text = (DOCS / "scenario.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```yaml\n(.*?)```", text, re.S)
    return [b for b in blocks if re.search(r"^robot:", b, re.M) and re.search(r"^path:", b, re.M)]


def test_scenario_md_examples_validate_and_load(validator):
    from drakerelax.scenario import scenario_from_yaml

    examples = _doc_examples()
    assert len(examples) >= 3
    for text in examples:
        errors = [e.message for e in validator.iter_errors(json_schema.read_document(text))]
        assert not errors, f"{errors[:3]} in\n{text}"
        # The real loader: the robot built, every via-point reached by the IK chain.
        scenario = scenario_from_yaml(text)
        assert len(scenario.volumes) >= 3


def _small():
    from small_case import small_carm_yaml

    return yaml.safe_load(small_carm_yaml())


def _mutate(change):
    data = _small()
    change(data)
    return data


def _set(path, value):
    def change(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return change


def _delete(path):
    def change(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        del node[path[-1]]

    return change


#: Bad files: (the change to the small case, the key the loader's message names).
BAD = {
    "misspelled key": (
        _set(["path", 0, "cone_arc", "distance_tolerence"], 0.02),
        "distance_tolerence",
    ),
    "unknown top-level key": (_set(["sample_rate"], 250), "sample_rate"),
    "wrong type": (_set(["sample_rate_hz"], "fast"), "sample_rate_hz"),
    "negative tolerance": (
        _set(["path", 0, "cone_arc", "distance_tolerance"], -0.02),
        "distance_tolerance",
    ),
    "zero duration": (_set(["motion_law", "trapezoidal", "duration"], 0), "duration"),
    "two laws": (_set(["motion_law", "minimum_jerk"], {"duration": 4.0}), "motion_law"),
    "unknown cost": (_set(["cost"], "max_jerk"), "cost"),
    "vector of 2": (_set(["path", 0, "cone_arc", "isocenter"], [1.7, 0.0]), "isocenter"),
    "missing motion law": (_delete(["motion_law"]), "motion_law"),
    "missing tool frame": (_delete(["robot", "tool_frame"]), "tool_frame"),
    "missing cone radius": (_delete(["path", 0, "cone_arc", "radius"]), "radius"),
    "one via-volume": (
        _set(
            ["path"],
            [{"fixed_pose": {"position": [1.7, 0.0, 0.25], "rpy_deg": [0, 0, 0]}}],
        ),
        "path",
    ),
    "accel fraction above 0.5": (
        _set(["motion_law", "trapezoidal", "accel_fraction"], 0.6),
        "accel_fraction",
    ),
    "integer setting given a fraction": (
        _set(["optimizer", "iterations"], 2.5),
        "optimizer.iterations",
    ),
    "unknown LP solver": (
        _set(["optimizer", "minimax"], {"lp_solver": "simplex"}),
        "optimizer.minimax.lp_solver",
    ),
}


@pytest.mark.parametrize("name", BAD)
def test_known_bad_files_fail_the_schema_and_the_loader(validator, name):
    from drakerelax.errors import DrakeRelaxError
    from drakerelax.scenario import scenario_from_yaml

    change, key = BAD[name]
    data = _mutate(change)
    assert not validator.is_valid(data), f"{name}: the schema accepts it"
    with pytest.raises(DrakeRelaxError, match=re.escape(key)):
        scenario_from_yaml(yaml.safe_dump(data))


def test_the_small_case_itself_validates(validator):
    assert validator.is_valid(_small())


def test_an_unknown_method_fails_the_schema_and_optimize(validator):
    from drakerelax.errors import DrakeRelaxError
    from drakerelax.scenario.schema import OptimizerSpec
    from drakerelax.search.driver import method_settings

    assert not validator.is_valid(_mutate(_set(["optimizer", "method"], "newton")))
    with pytest.raises(DrakeRelaxError, match="unknown method"):  # checked when it runs
        method_settings("newton", OptimizerSpec(method="newton"), {})


def test_numbers_read_as_yaml_1_2():
    # PyYAML reads 1e-3 as a string (YAML 1.1); the loader, editors and the schema's
    # reader as a number.
    assert yaml.safe_load("x: 1e-3")["x"] == "1e-3"
    assert json_schema.read_document("x: 1e-3\ny: -2.5E+2")["x"] == 1e-3


def _property(document, definition, name):
    node = document if definition is None else document["$defs"][definition]
    return node["properties"][name]


def test_required_keys_are_exactly_those_whose_default_the_schema_refuses():
    document = json_schema.scenario_json_schema()
    for cls in _dataclasses(schema.ScenarioSpec):
        name = cls.__name__
        node = document if cls is schema.ScenarioSpec else document["$defs"][name]
        required = set(node.get("required", ()))
        for f in dataclasses.fields(cls):
            if f.default is not dataclasses.MISSING:
                default = f.default
            else:
                default = f.default_factory()
            if dataclasses.is_dataclass(default):
                continue
            sub = dict(node["properties"][f.name], **{"$defs": document["$defs"]})
            accepted = jsonschema.Draft202012Validator(sub).is_valid(default)
            assert accepted != (f.name in required), f"{name}.{f.name}: default {default!r}"


def _dataclasses(cls, seen=None):
    seen = {} if seen is None else seen
    if cls.__name__ not in seen:
        seen[cls.__name__] = cls
        for hint in typing.get_type_hints(cls).values():
            inner, _ = _inner(hint)
            if inner is not None:
                _dataclasses(inner, seen)
    return list(seen.values())


def test_every_property_has_a_description():
    document = json_schema.scenario_json_schema()
    missing = [
        f"{where}.{name}"
        for where, node in [("<top level>", document), *document["$defs"].items()]
        for name, prop in node["properties"].items()
        if not prop.get("description")
    ]
    assert not missing


def test_enums_and_bounds_match_the_registries():
    from drakerelax.costs import COSTS
    from drakerelax.robot import IK_SOLVERS
    from drakerelax.robot.obstacles import MAX_SIZE_M
    from drakerelax.scenario import build
    from drakerelax.search import METHODS

    rules = json_schema_rules
    enums = rules.ENUMS
    assert set(enums["ScenarioSpec.cost"]) == set(COSTS)
    assert set(enums["RobotSpec.ik"]) == set(IK_SOLVERS)
    assert set(enums["OptimizerSpec.method"]) == set(METHODS)
    assert set(enums["PlacementSpec.objective"]) == set(build.PLACEMENT_OBJECTIVES)
    assert rules.MAX_PLACEMENT_SAMPLES == build.MAX_PLACEMENT_SAMPLES
    assert rules.MAX_SWEEP_VALUES == build.MAX_SWEEP_VALUES
    assert rules.MAX_OBSTACLE_SIZE_M == MAX_SIZE_M


def test_the_bundled_schema_file_is_the_generated_one():
    # models/scenario.schema.json, which `drakerelax schema` prints without Drake.
    bundled = DOCS.parent / "models" / "scenario.schema.json"
    assert bundled.read_text(encoding="utf-8") == json_schema.schema_text(), (
        "regenerate it: python -m drakerelax.scenario.json_schema > models/scenario.schema.json"
    )


def test_json_schema_modules_import_no_drake_of_their_own():
    # Their own imports: the standard library, PyYAML and drakerelax's scenario schema
    # (whose own imports are the package's business, not these modules').
    stdlib = {"dataclasses", "inspect", "json", "math", "re", "sys", "typing", "yaml"}
    allowed = {
        "drakerelax.limits",
        "drakerelax.scenario",
        "drakerelax.scenario.settings",
        "drakerelax.scenario.json_schema_rules",
    }
    for module in (json_schema, json_schema_rules):
        imported = set()
        for node in ast.walk(ast.parse(inspect.getsource(module))):
            if isinstance(node, ast.Import):
                imported |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                imported.add(node.module)
        outside = {m for m in imported if m.split(".")[0] not in stdlib} - allowed
        assert not outside, (module.__name__, outside)


# -- the outputs -------------------------------------------------------------------------


def _keys(value, prefix=""):
    """Every key path of a JSON value: ``a``, ``a.b``, ``a[].b`` (lists of objects)."""
    if isinstance(value, dict):
        for key, item in value.items():
            path = f"{prefix}.{key}" if prefix else key
            yield path
            yield from _keys(item, path)
    elif isinstance(value, list):
        for item in value:
            yield from _keys(item, f"{prefix}[]")


def _summary_keys_in_source():
    """The literal keys :func:`drakerelax.io.outputs.summary` writes, conditional ones
    included (read from its source)."""
    from drakerelax.io import outputs

    tree = ast.parse(inspect.getsource(outputs.summary))
    keys = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            keys |= {k.value for k in node.keys if isinstance(k, ast.Constant)}
        elif isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Constant):
            if isinstance(node.ctx, ast.Store):
                keys.add(node.slice.value)
    return keys


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A small real run saved: the small arc under rubber band (2 sweeps), with a case-B
    law search (5 nodes, 1 sweep), a far obstacle (the clearance keys) and an
    approach/retract program (``segments``)."""
    import drakerelax as dr
    from drakerelax.scenario import scenario_from_yaml
    from drakerelax.trajectory import robot_program

    data = _small()
    data["optimizer"] = {"iterations": 2, "motion_law": {"nodes": 5, "iterations": 1}}
    data["environment"] = [{"sphere": {"name": "probe", "position": [5, 5, 5], "radius": 0.1}}]
    data["clearance"] = {"min_distance": 0.05, "self_collision": False}
    scenario = scenario_from_yaml(yaml.safe_dump(data))
    result = dr.optimize(scenario, "rubber_band", iterations=2)
    robot = scenario.robot
    home = result.trajectory.via_q[0] + 0.05
    program = robot_program(
        result.trajectory,
        home,
        robot.velocity_limits,
        robot.acceleration_limits,
        None,
        scenario.sample_rate_hz,
    )
    out = tmp_path_factory.mktemp("saved")
    result.with_program(program).save(out)
    return out


def test_save_writes_the_documented_files(saved):
    sections = _sections(DOCS / "outputs.md")
    written = {p.name for p in saved.iterdir() if not p.name.startswith(".")}
    assert written == {"summary.json", "trajectory.csv", "via_points.json", "parameters.json"}
    assert written <= set(sections)


def test_every_summary_key_is_documented(saved):
    summary = json.loads((saved / "summary.json").read_text())
    keys = set(_keys(summary)) | _summary_keys_in_source()
    # The run reached the conditional parts (else the test would check less than it says).
    for key in ("initial_clearance.min_clearance_m", "segments[].start_s", "motion_law_nodes"):
        assert key in keys
    text = _sections(DOCS / "outputs.md")["summary.json"]
    missing = sorted(k for k in keys if f"`{k}`" not in text)
    assert not missing, f"docs/outputs.md (summary.json) lacks {missing}"
    # A violation's fields, from the record itself (the run may have none).
    from drakerelax.check.limits import Violation

    for f in dataclasses.fields(Violation):
        assert f"`violations[].{f.name}`" in text


def test_via_points_and_trajectory_columns_are_documented(saved):
    sections = _sections(DOCS / "outputs.md")
    points = json.loads((saved / "via_points.json").read_text())
    keys = set().union(*(set(_keys(point)) for point in points))
    assert "deviation_deg" in keys
    missing = sorted(k for k in keys if f"`{k}`" not in sections["via_points.json"])
    assert not missing, f"docs/outputs.md (via_points.json) lacks {missing}"
    header = (saved / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t" and header[-1] == "segment"
    for column in ("`t`", "`segment`"):
        assert column in sections["trajectory.csv"]
    # The rows are the sample grid, re-derived: k / rate from 0, 17 significant digits.
    rows = np.loadtxt(saved / "trajectory.csv", delimiter=",", skiprows=1, usecols=[0])
    assert rows[0] == 0.0 and np.allclose(np.diff(rows), 1 / 250.0)


def _find(package, name):
    """``name`` from ``package`` or, once the package is split, from one of its modules."""
    module = importlib.import_module(package)
    if hasattr(module, name):
        return getattr(module, name)
    for info in pkgutil.iter_modules(getattr(module, "__path__", [])):
        sub = importlib.import_module(f"{package}.{info.name}")
        if hasattr(sub, name):
            return getattr(sub, name)
    raise AssertionError(f"{package}.{name} not found")


def test_outputs_md_names_the_other_files():
    from drakerelax.io import files
    from drakerelax.io.program import FORMATS

    text = (DOCS / "outputs.md").read_text(encoding="utf-8")
    Placement = _find("drakerelax.search.placement", "Placement")

    for name in (files.JOURNAL, files.LOCK, "report.html", "placement.csv", "batch.csv"):
        assert f"`{name}`" in text
    for module in FORMATS.values():
        assert f"`{module.DEFAULT_NAME}`" in text
    for column in _find("drakerelax.batch", "COLUMNS"):
        assert f"`{column}`" in _sections(DOCS / "outputs.md")["batch.csv"]
    placement = _sections(DOCS / "outputs.md")["placement.csv"]
    dummy = Placement(0, "sample", (0.0, 0.0, 0.0), 0.0, "ok")
    for column in dummy.row():
        assert f"`{column}`" in placement


def test_methods_md_names_every_setting_and_stop_reason():
    from drakerelax.errors import StopReason
    from drakerelax.search import METHODS

    sections = _sections(DOCS / "methods.md")
    for cls, section in (
        (schema.MinimaxSettings, "optimizer.minimax"),
        (schema.GlobalSettings, "optimizer.global_search"),
        (schema.MotionLawSearchSpec, "optimizer.motion_law"),
        (schema.PlacementSpec, "placement"),
    ):
        for f in dataclasses.fields(cls):
            assert re.search(rf"^\|\s*`{f.name}`\s*\|", sections[section], re.M), (section, f.name)
    rubber = sections["rubber_band"]
    for f in dataclasses.fields(METHODS["rubber_band"].settings):
        assert f"`{f.name}`" in rubber
    text = (DOCS / "methods.md").read_text(encoding="utf-8")
    for reason in StopReason:
        assert f"`{reason.value}`" in text
    for method in METHODS:
        assert method in sections


def test_readme_links_the_docs_not_design_md():
    readme = (DOCS.parent / "README.md").read_text(encoding="utf-8")
    assert "DESIGN.md" not in readme
    for name in ("docs/scenario.md", "docs/outputs.md", "docs/methods.md"):
        assert f"]({name}" in readme
        assert (DOCS.parent / name).is_file()
