"""Mutated scenario files, and the check of one case: shared by the fuzz tests
(tests/test_fuzz.py, hypothesis) and the long run (benchmarks/fuzz_scenarios.py).

A case is a dict of files (name → bytes) with the scenario as ``scenario.yaml``: one of
the bundled scenarios, the small C-arm case or a small pose-ball scenario, mutated the
ways the reliability issue lists (type swaps, NaN/inf/huge numbers, wrong-length
vectors, empty lists, missing/unknown/duplicate keys, unicode, encodings, YAML tags and
aliases, broken or missing model files, long paths, unbounded work). :func:`check_case`
loads it with ``dr.load_scenario`` and, when accepted, evaluates the nominal path; it
returns the outcome class and a detail line.
"""

import math
import random
import re
import warnings
from pathlib import Path

import yaml
from small_case import small_carm_yaml

MODELS = Path(__file__).resolve().parents[1] / "models"

POSE_BALL_YAML = """
name: small_pose_ball
robot:
  model: package://drakerelax/robots/ur5e.urdf
  tool_frame: tool0
  q_seed: [0.2, -1.3, 1.5, -1.8, -1.5, 0.1]
  acceleration_limits: [10, 10, 10, 10, 10, 10]
path:
  - pose_ball: {position: [0.5608, 0.2569, 0.3977], rpy_deg: [-178.736, 4.202, -84.165],
                radius: 0.003, axis_tolerance_deg: 5, roll_tolerance_deg: 180}
  - pose_ball: {position: [0.5366, 0.3828, 0.3974], rpy_deg: [-179.747, 6.19, -80.35],
                radius: 0.003, axis_tolerance_deg: 5, roll_tolerance_deg: 10}
  - pose_ball: {position: [0.4816, 0.5075, 0.3934], rpy_deg: [178.736, 7.952, -76.604],
                radius: 0.003, axis_tolerance_deg: 5, roll_tolerance_deg: 180}
  - fixed_pose: {position: [0.3955, 0.6229, 0.3858], rpy_deg: [176.756, 9.387, -72.934]}
motion_law:
  minimum_jerk: {duration: 3.0}
cost: max_joint_jerk
sample_rate_hz: 100
optimizer: {method: rubber_band, iterations: 1}
"""


def base_scenarios():
    """Name → YAML text of every scenario the fuzzer mutates."""
    bases = {p.stem: p.read_text() for p in sorted((MODELS / "scenarios").glob("*.yaml"))}
    bases["small_carm"] = small_carm_yaml()
    bases["small_pose_ball"] = POSE_BALL_YAML
    return bases


BASES = base_scenarios()
NAMES = sorted(BASES)

# -- values a mutation puts in place of another --------------------------------------
EVIL_NUMBERS = [
    math.nan, math.inf, -math.inf, 1e308, -1e308, 1e300, 5e-324, -5e-324, 0.0, -0.0, -1.0,
    1e-9, 1e9, 1e10, -(2**63), 2**63, 2**64, 10**30, 3, 0, -1, 360.0, 1e-300, 89.99999, 90.0,
]  # fmt: skip
EVIL_SCALARS = [
    "abc", "", "1e3", "0x10", "nan", ".inf", "yes", "null", "é∂∑", "a\nb", "\u2028", "x" * 5000,
    True, False, None,
]  # fmt: skip
EVIL_KEYS = ["bogus", "a\nb", "ünïcødé", "x" * 300, "_private", "", "1", "robot\t", "\u202e"]


def _evil_value(rng):
    kind = rng.randrange(8)
    if kind < 3:
        return rng.choice(EVIL_NUMBERS)
    if kind < 5:
        return rng.choice(EVIL_SCALARS)
    if kind == 5:
        return [rng.choice(EVIL_NUMBERS) for _ in range(rng.choice([0, 1, 2, 3, 4, 7, 200]))]
    if kind == 6:
        return {rng.choice(EVIL_KEYS): rng.choice(EVIL_NUMBERS)}
    return rng.choice([[], {}, [[1, 2, 3]], [None], ["a", "b", "c"]])


def _paths(tree, prefix=()):
    """Every (path, value) in a nested dict/list tree."""
    yield prefix, tree
    if isinstance(tree, dict):
        for key, value in tree.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(tree, list):
        for k, value in enumerate(tree):
            yield from _paths(value, prefix + (k,))


def _parent(tree, path):
    for key in path[:-1]:
        tree = tree[key]
    return tree


def _tree_mutation(rng, tree):
    """Mutate a parsed scenario in place (one to three edits)."""
    for _ in range(rng.choice([1, 1, 1, 2, 3])):
        paths = [p for p, _ in _paths(tree) if p]
        if not paths:
            return
        path = rng.choice(paths)
        parent, key = _parent(tree, path), path[-1]
        value = parent[key]
        op = rng.randrange(10)
        if op < 3:
            parent[key] = _evil_value(rng)
        elif op == 3 and isinstance(parent, dict):
            del parent[key]
        elif op == 4 and isinstance(parent, dict):
            parent[rng.choice(EVIL_KEYS)] = value
        elif op == 5 and isinstance(value, list):
            parent[key] = (
                value[: rng.randrange(len(value) + 1)]
                if rng.random() < 0.5
                else (value + value[: rng.randrange(1, 4)] if value else [1.0])
            )
        elif op == 6 and isinstance(value, (int, float)) and not isinstance(value, bool):
            parent[key] = value * rng.choice([1e9, 1e-9, -1, 1e300, 0, 1e6, 1e-6, 3.7])
        elif op == 7 and isinstance(value, (int, float)) and not isinstance(value, bool):
            parent[key] = rng.choice([float(value), int(value) if math.isfinite(value) else 0,
                                      str(value), [value]])  # fmt: skip
        elif op == 8:
            _work_mutation(rng, tree)
        else:
            parent[key] = rng.choice([value, [value], {"x": value}, None])


def _work_mutation(rng, tree):
    """Ask for unbounded work: tiny arc steps, huge rates and durations, many nodes."""
    choice = rng.randrange(6)
    if choice == 0:
        path = tree.get("path")
        for entry in path if isinstance(path, list) else []:
            if isinstance(entry, dict) and isinstance(entry.get("cone_arc"), dict):
                entry["cone_arc"]["step_deg"] = rng.choice([1e-9, 1e-3, 0.01, 0.02, 1e-300])
    elif choice == 1:
        tree["sample_rate_hz"] = rng.choice([1e6, 1e9, 4e5, 1e12, 1e-6])
    elif choice == 2:
        law = tree.get("motion_law")
        if isinstance(law, dict):
            for spec in law.values():
                if isinstance(spec, dict):
                    spec["duration"] = rng.choice([1e6, 1e9, 1e-9, 4000.0])
    elif choice == 3:
        tree["motion_law"] = {"trapezoidal": {"duration": 4.0, "nodes": rng.choice(
            [10**9, 2000, 1001, 1000, 2])}}  # fmt: skip
    elif choice == 4:
        tree["motion_law"] = {"nodes": {"duration": 4.0, "values": [0.0] * rng.choice(
            [5000, 2, 1001])}}  # fmt: skip
    else:
        path = tree.get("path")
        if isinstance(path, list) and path:
            tree["path"] = path * rng.choice([2, 100, 600])


def _text_mutation(rng, text):
    """Mutate the YAML text itself: syntax, tabs, documents, directives, tags, aliases,
    duplicate keys, control characters, truncation."""
    lines = text.splitlines(keepends=True)
    op = rng.randrange(16)
    k = rng.randrange(len(lines)) if lines else 0
    if op == 0 and lines:
        lines[k] = "\t" + lines[k]
    elif op == 1 and lines:
        lines.insert(k, lines[k])  # a duplicate key, most often
    elif op == 2:
        lines.insert(k, "---\n")
    elif op == 3:
        lines.insert(
            0, rng.choice(["%YAML 2.0\n---\n", "%YAML 1.1\n---\n", "%TAG ! tag:x:\n---\n"])
        )
    elif op == 4 and lines:
        lines[k] = re.sub(r":\s+(\S)", r": *undefined \1", lines[k], count=1)
    elif op == 5 and lines:
        tag = rng.choice(
            [
                "!!python/object/apply:os.system ['true']",
                "!custom",
                "!!binary",
                "!!python/name:os.system",
                "!!set",
                "!!timestamp",
                "!!float",
                "!!str",
            ]
        )
        lines[k] = re.sub(r":\s+", f": {tag} ", lines[k], count=1)
    elif op == 6:
        cut = rng.randrange(len(text) + 1)
        return text[:cut]
    elif op == 7:
        return _alias_bomb(rng) + text
    elif op == 8 and lines:
        lines[k] = lines[k].replace(":", "", 1)
    elif op == 9 and lines:
        lines[k] = "  " * rng.randrange(1, 4) + lines[k]
    elif op == 10:
        pos = rng.randrange(len(text) + 1)
        return (
            text[:pos]
            + rng.choice(
                [
                    "\x00",
                    "\x07",
                    "\ufeff",
                    "\x85",
                    "\u2028",
                    "{",
                    "[",
                    "&a",
                    "*",
                    "'",
                    '"',
                    "|",
                    ">",
                    "? ",
                    "<<: ",
                ]
            )
            + text[pos:]
        )
    elif op == 11:
        lines.append(f"{rng.choice(EVIL_KEYS)!r}: 1\n".replace("'", '"'))
    elif op == 12:
        lines.append("_anchors: &base {model: package://drakerelax/robots/ur5e.urdf}\n")
        lines.append("robot: {<<: *base, tool_frame: tool0}\n")
    elif op == 13:
        lines.insert(k, "name: &a [*a]\n" if rng.random() < 0.5 else "x: &b {<<: *b}\n")
    elif op == 14 and lines:
        lines[k] = lines[k].rstrip("\n") + " # " + "ü" * rng.randrange(1, 50) + "\n"
    else:
        lines.insert(k, "- 1\n")
    return "".join(lines)


def _alias_bomb(rng):
    levels = rng.choice([4, 9, 12])
    out = '_l0: &l0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    for i in range(1, levels):
        out += f"_l{i}: &l{i} [" + ",".join([f"*l{i - 1}"] * 9) + "]\n"
    target = rng.choice(["robot: {q_seed: *l%d}\n", "path: *l%d\n", "bogus: *l%d\n"])
    return out + target % (levels - 1)


def _model_mutation(rng, tree, files):
    """A broken or missing robot model (written beside the scenario), or an odd path."""
    robot = tree.get("robot")
    if not isinstance(robot, dict):
        return
    model = robot.get("model") if isinstance(robot.get("model"), str) else ""
    name = "ur5e.urdf" if "ur5e" in model else "carm_robot.urdf"
    urdf = (MODELS / "robots" / name).read_text()
    op = rng.randrange(12)
    if op == 0:
        urdf = re.sub(r'xyz="[^"]*"', 'xyz="1e308 -1e308 nan"', urdf, count=rng.randrange(1, 4))
    elif op == 1:
        urdf = re.sub(r'lower="([^"]*)" upper="([^"]*)"', r'lower="\2" upper="\1"', urdf, count=1)
    elif op == 2:
        urdf = urdf[: rng.randrange(len(urdf))]
    elif op == 3:
        velocity = rng.choice(["5e-324", "0", "-1", "abc", "inf"])
        urdf = re.sub(r'velocity="[^"]*"', f'velocity="{velocity}"', urdf, count=1)
    elif op == 4:
        urdf = re.sub(r'rpy="[^"]*"', 'rpy="1 2"', urdf, count=1)
    elif op == 5:
        urdf = re.sub(r'value="[^"]*"', 'value="nan"', urdf, count=1)
    elif op == 6:
        robot["model"] = rng.choice(["/etc/passwd", "/etc/shadow", "/", ".", "x" * 5000 + ".urdf",
                                     "no\x00pe.urdf", "missing.urdf", "package://nope/x.urdf",
                                     "package://drakerelax/robots/none.urdf", "~/x.sdf",
                                     "scenario.yaml", "a/" * 2000 + "b.urdf"])  # fmt: skip
        return
    elif op == 7:
        files["robot.xml"] = b"<robot name='x'><link name='a'/></robot>"
        robot["model"] = "robot.xml"
        return
    elif op == 8:
        files["robot.sdf"] = b"<?xml version='1.0'?><sdf version='1.7'><model name='m'>" + (
            b"<link name='l'><pose>nan 0 0 0 0 0</pose></link></model></sdf>"
        )
        robot["model"] = "robot.sdf"
        return
    elif op == 9:
        files["robot.urdf"] = ("<!DOCTYPE r [<!ENTITY a 'aaaaaaaaaa'>" + "".join(
            f"<!ENTITY a{i} '{('&a' + (str(i - 1) if i else '') + ';') * 10}'>" for i in range(8)
        ) + "]><robot name='&a7;'/>").encode()  # fmt: skip
        robot["model"] = "robot.urdf"
        return
    elif op == 10:
        urdf = urdf.replace("<joint", "<joint\t", 1).replace('name="', 'name="é\n', 1)
    else:
        urdf = re.sub(r'effort="[^"]*"', 'effort="1e400"', urdf, count=1)
    files["robot.urdf"] = urdf.encode()
    robot["model"] = "robot.urdf"


def mutate(rng):
    """A random case: (base name, files)."""
    name = rng.choice(NAMES)
    text = BASES[name]
    files = {}
    kind = rng.randrange(10)
    if kind < 5 or kind == 9:
        tree = yaml.safe_load(text)
        if kind == 9:
            _model_mutation(rng, tree, files)
        else:
            _tree_mutation(rng, tree)
        text = yaml.safe_dump(tree, allow_unicode=rng.random() < 0.5, sort_keys=False, width=10**6)
    elif kind < 8:
        text = _text_mutation(rng, text)
    if kind == 8:
        data = rng.choice([
            lambda t: t.encode("utf-16"), lambda t: t.encode("utf-16-le"),
            lambda t: t.encode("utf-32"), lambda t: ("é" + t).encode("latin-1", "replace"),
            lambda t: b"\xff\xfe\xfd" + t.encode(), lambda t: t.encode()[: len(t) // 2] + b"\x80",
            lambda t: b"", lambda t: b"\n\n# only a comment\n", lambda t: ("\ufeff" + t).encode(),
        ])(text)  # fmt: skip
    else:
        data = text.encode("utf-8", "surrogatepass")
    files["scenario.yaml"] = data
    return name, files


def case(seed, index):
    """Case ``index`` of the seeded sequence (reproducible across processes)."""
    return mutate(random.Random(f"{seed}:{index}"))


def check_case(folder, files, evaluate=True):
    """Write ``files`` into ``folder``, load the scenario, evaluate its nominal path.

    Returns
    -------
    (outcome, detail)
        outcome: "accepted", "rejected" (a one-line DrakeRelaxError), "multi-line" (a
        DrakeRelaxError whose message has several lines or is over 500 characters),
        "warning" (a numpy warning before a rejection), "other" (another exception).
    """
    import drakerelax as dr
    from drakerelax.evaluation.evaluator import Evaluator

    folder = Path(folder)
    for name, data in files.items():
        (folder / name).write_bytes(data)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            scenario = dr.load_scenario(folder / "scenario.yaml")
            if evaluate:
                Evaluator.of(scenario).initial()
        except dr.DrakeRelaxError as error:
            message = str(error)
            if "\n" in message or "\r" in message or len(message) > 500:
                return "multi-line", message[:300]
            noisy = [w for w in caught if issubclass(w.category, RuntimeWarning)]
            if noisy:
                return "warning", f"{noisy[0].message} before: {message}"
            return "rejected", message
        except Exception as error:  # what the fuzzer is for: anything else is a bug
            return "other", f"{type(error).__name__}: {str(error)[:200]}"
    return "accepted", scenario.name
