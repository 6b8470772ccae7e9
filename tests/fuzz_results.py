"""Corrupted result folders, and the check of one: shared by the fuzz test
(tests/test_fuzz_results.py) and the long run (benchmarks/fuzz_results.py).

A case is a small saved result (:func:`make_bases`: a feasible one, and a second one
from another run to mix with) with one defect put in, the ways the reliability issue
lists: NaN/inf/huge/wrong-typed fields, missing or unknown keys, an unknown cost name,
rows missing, repeated, moved or off the grid, cells NaN, wrong-length or NaN via
configurations, via times beyond the end, files truncated, not UTF-8, 100,000-deep
JSON, duplicate keys, huge (sparse) files, a directory, a FIFO or a device in a file's
place, the files of two runs mixed, and values that are well-formed but wrong (a moved
sample, a moved via-point, a scaled cost). A corrupted trajectory.csv or
via_points.json is usually "re-sealed" (summary.json's digests recomputed, as an
attacker would) so that the field checks are reached, not only the set check.

:func:`run_case` feeds the folder to ``check_result`` (what ``drakerelax check`` and
the pytest plugin's ``drakerelax_check`` run), the plugin's ``assert_*`` methods and
``export`` to both formats, and classifies what each did.
"""

import copy
import hashlib
import io
import json
import math
import os
import random
from contextlib import redirect_stderr
from pathlib import Path

FILES = ("summary.json", "trajectory.csv", "via_points.json")

EVIL_NUMBERS = [math.nan, math.inf, -math.inf, 1e308, -1e308, 1e400, -1.0, 0.0, 5e-324, -(2**70)]
EVIL_VALUES = ["abc", "", None, True, [], {}, [1, 2], {"a": 1}, "1e3", "x" * 10_000, "a\nb"]
#: summary.json keys a result's reader must check, and what must hold of each.
SUMMARY_KEYS = {
    "scenario": "name",
    "cost_name": "cost_name",
    "units": "name",
    "cost": "non_negative",
    "duration_s": "positive",
    "sample_rate_hz": "positive",
    "feasible": "bool",
    "history": "numbers",
    "iterations": "count",
    "evaluations": "count",
    "initial_cost": "nullable",
    "violations": "list",
    "stopped_by": "stop",
}


def make_bases(folder):
    """Two saved results of the small C-arm case at 100 Hz, 2 s (about 200 rows): the
    feasible initial path ("a") and a path after one sweep ("b"). Returns
    ``(scenario, {"a": files, "b": files})`` with files name → bytes; the scenario is
    also written to ``folder/scenario.yaml``."""
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from small_case import small_carm_yaml

    import drakerelax as dr

    text = small_carm_yaml(duration=2.0).replace("sample_rate_hz: 250", "sample_rate_hz: 100")
    Path(folder).mkdir(parents=True, exist_ok=True)
    (Path(folder) / "scenario.yaml").write_text(text)
    scenario = dr.load_scenario(Path(folder) / "scenario.yaml")
    bases = {}
    for name, iterations in (("a", 0), ("b", 1)):
        result = dr.optimize(scenario, "rubber_band", iterations=iterations)
        result.save(Path(folder) / name)
        bases[name] = {f: (Path(folder) / name / f).read_bytes() for f in FILES}
    return scenario, bases


def _reseal(files):
    """summary.json's digests of the other two files recomputed (when it parses)."""
    try:
        summary = json.loads(files["summary.json"])
    except (ValueError, TypeError, RecursionError):
        return files
    if not isinstance(summary, dict) or not isinstance(summary.get("set"), dict):
        return files
    digests = {}
    for name in ("trajectory.csv", "via_points.json"):
        if isinstance(files.get(name), bytes):
            digests[name] = hashlib.sha256(files[name]).hexdigest()
    summary["set"] = {**summary["set"], "sha256": digests}
    return {**files, "summary.json": json.dumps(summary, indent=1).encode()}


# -- mutations: each returns (label, files, structural) ----------------------------------
# ``structural``: the file is malformed (not merely wrong), so export must refuse it too
# when it is trajectory.csv or summary.json.
def _summary_field(rng, files):
    summary = json.loads(files["summary.json"])
    key = rng.choice(list(SUMMARY_KEYS))
    rule = SUMMARY_KEYS[key]
    candidates = [v for v in EVIL_NUMBERS + EVIL_VALUES if _breaks(rule, v)]
    value = rng.choice(candidates)
    summary[key] = value
    text = json.dumps(summary, indent=1, allow_nan=True)
    return (
        f"summary.json {key} = {str(value)[:30]!r}",
        {**files, "summary.json": text.encode()},
        True,
    )


def _breaks(rule, value):
    """Whether ``value`` is invalid under ``rule`` (so the mutation is a defect)."""
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    finite = number and math.isfinite(float(value)) and abs(value) < 1e300
    if rule == "positive":
        return not (finite and value > 0) or value >= 1e300 or (finite and value < 1e-300)
    if rule in ("non_negative",):
        return not (finite and value >= 0)
    if rule == "nullable":
        return value is not None and not (finite and value >= 0)
    if rule == "count":
        return not (isinstance(value, int) and not isinstance(value, bool) and 0 <= value)
    if rule == "bool":
        return not isinstance(value, bool)
    if rule == "numbers":
        return not isinstance(value, list) or any(
            not (isinstance(v, (int, float)) and math.isfinite(v)) for v in value
        )
    if rule == "list":
        return not isinstance(value, list) or any(not isinstance(v, dict) for v in value)
    if rule == "name":
        return not (isinstance(value, str) and value and value.isprintable() and len(value) < 200)
    return True  # cost_name, stop: no evil value is a known name


def _summary_semantic(rng, files):
    summary = json.loads(files["summary.json"])
    choice = rng.randrange(7)
    if choice == 0:
        summary["cost"] = summary["cost"] * rng.choice([1.5, 0.5, 10.0])
        what = "cost scaled"
    elif choice == 1:
        summary["cost"] = 0
        what = "cost 0"
    elif choice == 2:
        summary["sample_rate_hz"] = rng.choice([50.0, 99.0, 125.0, 200.0, 1e308, 1e9])
        what = f"sample_rate_hz {summary['sample_rate_hz']}"
    elif choice == 3:
        summary["duration_s"] = rng.choice([1.0, 2.5, 1.99, 1e-300, 5e-324, 1e9])
        what = f"duration_s {summary['duration_s']}"
    elif choice == 4:
        summary["cost_name"] = rng.choice(["max_joint_jerkk", "MAX_JOINT_JERK", "x", "a\nb"])
        what = "unknown cost_name"
    elif choice == 5:
        del summary[rng.choice(["cost", "sample_rate_hz", "duration_s", "cost_name", "units"])]
        what = "a required key missing"
    else:
        summary["segments"] = rng.choice(
            [
                [{"name": "motion", "start_s": 0.5, "duration_s": 2.0}],
                [
                    {"name": "approach", "start_s": 0.0, "duration_s": 1.0},
                    {"name": "motion", "start_s": 1.0, "duration_s": 2.0},
                ],  # fmt: skip
                [{"name": "motion\nx", "start_s": 0.0, "duration_s": 2.0}],
                "motion",
                [],
            ]
        )
        what = "segments"
    text = json.dumps(summary, indent=1)
    return f"summary.json {what}", {**files, "summary.json": text.encode()}, choice >= 2


def _json_syntax(rng, files):
    name = rng.choice(["summary.json", "via_points.json"])
    data = files[name]
    choice = rng.randrange(8)
    if choice == 0:
        data = data[: rng.randrange(len(data))]
    elif choice == 1:
        data = b"\xff\xfe" + data
    elif choice == 2:
        data = b"[" * 100_000 + b"]" * 100_000
    elif choice == 3:
        data = b"{" + b'"a": {' * 1000 + b"1" + b"}" * 1001
    elif choice == 4:
        data = data.replace(b'"', b"'", 1)
    elif choice == 5:
        data = b""
    elif choice == 6:
        data = data.replace(
            b"{", b'{"index": 0, ' if name == "via_points.json" else b'{"cost": 1,', 1
        )
    else:
        data = data.replace(b"0.", b"NaN, 0.", 1) if rng.random() < 0.5 else data + b"\x00"
    files = {**files, name: data}
    if name == "via_points.json":  # (re-sealing rewrites summary.json: not that one)
        files = _reseal(files)
    return f"{name} syntax {choice}", files, True


def _csv_rows(files):
    text = files["trajectory.csv"].decode()
    lines = text.split("\n")[:-1]
    return lines[0], lines[1:]


def _csv_bytes(header, rows):
    return ("\n".join([header] + rows) + "\n").encode()


def _csv(rng, files):
    header, rows = _csv_rows(files)
    rows = list(rows)
    choice = rng.randrange(16)
    structural = True
    i = rng.randrange(1, len(rows) - 1)
    if choice == 0:  # a cell
        cells = rows[i].split(",")
        cells[rng.randrange(len(cells))] = rng.choice(
            ["nan", "inf", "-inf", "1e308", "abc", "", "0x10", " ", "NaN", "1e400", "1,5"]
        )
        rows[i] = ",".join(cells)
    elif choice == 1:
        del rows[i]
    elif choice == 2:
        rows.insert(i, rows[i])
    elif choice == 3:
        rows[i], rows[i + 1] = rows[i + 1], rows[i]
    elif choice == 4:  # a time moved off the grid
        cells = rows[i].split(",")
        cells[0] = repr(float(cells[0]) + rng.choice([0.5, 1e-3, -0.3, 1e-4]) * 0.01)
        rows[i] = ",".join(cells)
    elif choice == 5:
        header = rng.choice(["", "x," + header[2:], header + ",extra", header.replace("t,", "T,")])
    elif choice == 6:
        name = rng.choice(["joint_a1\x07", "joint\u2028a1", "a1"])
        header = header.replace("joint_a1", name)
        structural = name != "a1"  # another joint's name is well-formed: check finds it
    elif choice == 7:
        rows = [",".join(["nan"] * len(r.split(","))) for r in rows]
    elif choice == 8:
        rows[i] = rows[i].rsplit(",", 1)[0]
    elif choice == 9:
        rows = rows[: rng.randrange(0, 3)]
    elif choice == 10:
        return (
            "trajectory.csv truncated",
            {**files, "trajectory.csv": _csv_bytes(header, rows)[:-40]},
            True,
        )
    elif choice == 11:
        data = _csv_bytes(header, rows)
        data = data[:100] + b"\xc3\x28" + data[100:]
        return "trajectory.csv not UTF-8", _reseal({**files, "trajectory.csv": data}), True
    elif choice == 12:  # rows past the end
        period = 0.01
        last = rows[-1].split(",")
        for k in range(1, rng.choice([2, 50])):
            rows.append(",".join([repr(float(last[0]) + k * period)] + last[1:]))
    elif choice == 13:  # a moved sample: well-formed, wrong
        cells = rows[i].split(",")
        j = rng.randrange(1, len(cells))
        cells[j] = repr(float(cells[j]) + rng.choice([0.01, -0.02, 0.1]))
        rows[i] = ",".join(cells)
        structural = False
    elif choice == 14:  # every time scaled: another rate
        rows = [",".join([repr(float(r.split(",")[0]) * 2)] + r.split(",")[1:]) for r in rows]
    else:
        rows[0] = ",".join(["0.01"] + rows[0].split(",")[1:])
    files = {**files, "trajectory.csv": _csv_bytes(header, rows)}
    if rng.random() < 0.8:
        files = _reseal(files)
    return f"trajectory.csv mutation {choice}", files, structural


def _via(rng, files):
    points = json.loads(files["via_points.json"])
    i = rng.randrange(len(points))
    choice = rng.randrange(11)
    structural = True
    if choice == 0:
        points[i]["q"] = points[i]["q"][: rng.choice([0, 1, 5])]
    elif choice == 1:
        points[i]["q"] = points[i]["q"] + [0.0]
    elif choice == 2:
        points[i]["q"][rng.randrange(6)] = rng.choice([None, "abc", 1e308, True, [1]])
    elif choice == 3:
        points[i]["time"] = rng.choice([1e308, -1.0, 100.0, None, "0.5"])
    elif choice == 4:
        points[i]["index"] = rng.choice([i + 1, -1, 0.5, "0"]) if i else 7
    elif choice == 5:
        del points[i]
        structural = False  # a via-point missing: a wrong count, found against the scenario
    elif choice == 6:
        points.append(copy.deepcopy(points[-1]) | {"index": len(points)})
        structural = False
    elif choice == 7:
        points[i]["q"][0] += 0.05  # moved: well-formed, wrong
        structural = False
    elif choice == 8:
        points = rng.choice([{}, "points", None, [None], [[1, 2]]])
    elif choice == 9:
        del points[i][rng.choice(["index", "time", "q"])]
    else:
        if len(points) > 1:
            j = (i + 1) % len(points)
            points[i]["time"], points[j]["time"] = points[j]["time"], points[i]["time"]
            if points[i]["time"] == points[j]["time"]:
                points[i]["time"] = -1.0
        else:
            points[i]["time"] = -1.0
    files = {**files, "via_points.json": json.dumps(points).encode()}
    if rng.random() < 0.8:
        files = _reseal(files)
    return f"via_points.json mutation {choice}", files, structural


def _filesystem(rng, files, others):
    name = rng.choice(FILES)
    choice = rng.randrange(6)
    if choice == 0:
        return f"{name} missing", {**files, name: None}, True
    if choice == 1:
        return f"{name} is a folder", {**files, name: ("dir",)}, True
    if choice == 2:
        return f"{name} is a FIFO", {**files, name: ("fifo",)}, True
    if choice == 3:
        return f"{name} is /dev/zero", {**files, name: ("symlink", "/dev/zero")}, True
    if choice == 4:
        return f"{name} huge", {**files, name: ("sparse", 300 * 1024 * 1024)}, True
    mixed = rng.choice(["trajectory.csv", "via_points.json"])
    return f"{mixed} from another run", {**files, mixed: others[mixed]}, False


def mutate(rng, bases):
    """One corrupted folder: ``(label, files, structural, file)``."""
    files = dict(bases["a"])
    kind = rng.choices(range(6), weights=[3, 2, 1, 4, 3, 1])[0]
    if kind == 0:
        label, files, structural = _summary_field(rng, files)
    elif kind == 1:
        label, files, structural = _summary_semantic(rng, files)
    elif kind == 2:
        label, files, structural = _json_syntax(rng, files)
    elif kind == 3:
        label, files, structural = _csv(rng, files)
    elif kind == 4:
        label, files, structural = _via(rng, files)
    else:
        label, files, structural = _filesystem(rng, files, bases["b"])
    return label, files, structural, label.split()[0]


def write_folder(folder, files):
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name, content in files.items():
        path = folder / name
        if content is None:
            continue
        if isinstance(content, bytes):
            path.write_bytes(content)
        elif content[0] == "dir":
            path.mkdir()
        elif content[0] == "fifo":
            os.mkfifo(path)
        elif content[0] == "symlink":
            path.symlink_to(content[1])
        elif content[0] == "sparse":
            with open(path, "wb") as stream:
                stream.truncate(content[1])


def _one_line(error):
    text = str(error)
    return "\n" not in text and len(text) <= 500


def run_case(scenario, folder, files, structural, file, scenario_file=None):
    """Every consumer on one corrupted folder: ``{consumer: (outcome, detail)}``.

    Outcomes: ``rejected`` (a one-line DrakeRelaxError or AssertionError naming the
    file), ``found`` (the check's report lists the problem), ``passed`` (reported ok:
    bad data passed), ``exported`` (export wrote a file), ``foreign`` (any other
    exception, or a message of several lines or without the file's name).
    """
    from drakerelax.errors import DrakeRelaxError
    from drakerelax.evaluation.costs import COSTS
    from drakerelax.io.program import export
    from drakerelax.testing import check_result

    write_folder(folder, files)
    out = {}
    names = (file, *FILES) if file in FILES else FILES
    try:
        report = check_result(scenario, folder)
    except AssertionError as error:
        named = any(n in str(error) for n in names)
        out["check"] = ("rejected", str(error)) if _one_line(error) and named else (
            "foreign", f"AssertionError not one line naming the file: {error!s:.300}")  # fmt: skip
        report = None
    except Exception as error:  # noqa: BLE001 -- what the fuzz looks for
        out["check"] = ("foreign", f"{type(error).__name__}: {error!s:.300}")
        report = None
    if report is not None:
        out["check"] = ("found", report.findings[0].message) if not report.ok else (
            "passed", "reported ok")  # fmt: skip
        failed = 0
        for method in ("assert_feasible", "assert_inside", "assert_cost_at_most"):
            try:
                getattr(report, method)(*(1e9,) if method == "assert_cost_at_most" else ())
            except AssertionError:
                failed += 1
            except Exception as error:  # noqa: BLE001
                out["plugin"] = ("foreign", f"{method}: {type(error).__name__}: {error!s:.300}")
                break
        else:
            out["plugin"] = ("found", f"{failed} asserts failed") if failed else (
                "passed", "every assert_* passed")  # fmt: skip
    for format in ("ros2", "urscript"):
        target = Path(folder).parent / f"{Path(folder).name}.{format}"
        try:
            # As ``drakerelax export`` calls it (with the cost registry); 40 points: cheap.
            export(folder, format, rate_hz=20, out=target, force=True, costs=COSTS)
            outcome = ("exported", "")
            if structural and file in ("summary.json", "trajectory.csv"):
                outcome = ("passed", "export accepted a malformed file")
        except DrakeRelaxError as error:
            outcome = ("rejected", str(error)) if _one_line(error) else ("foreign", str(error))
        except Exception as error:  # noqa: BLE001
            outcome = ("foreign", f"{type(error).__name__}: {error!s:.300}")
        out[f"export {format}"] = outcome
    if scenario_file is not None:  # the command line too: exit 1 or 2, one line for 2
        out["cli check"] = _cli(["check", str(scenario_file), str(folder)], accept=(1, 2))
    return out


def _cli(argv, accept):
    from drakerelax.cli.main import main

    stream = io.StringIO()
    with redirect_stderr(stream), redirect_stdout_to_null():
        code = main(argv)
    lines = stream.getvalue().strip().splitlines()
    if code not in accept:
        return ("passed", f"exit {code}")
    if code == 2 and len(lines) != 1:
        return ("foreign", f"exit 2 with {len(lines)} lines: {stream.getvalue()[:300]}")
    return ("rejected", f"exit {code}")


class redirect_stdout_to_null:  # noqa: N801 -- a context manager, named like contextlib's
    def __enter__(self):
        import contextlib

        self._stack = contextlib.ExitStack()
        self._stack.enter_context(contextlib.redirect_stdout(io.StringIO()))
        return self

    def __exit__(self, *exc):
        self._stack.close()
        return False


def bad_outcomes(outcomes):
    """The consumers that passed bad data or raised a foreign exception."""
    return {k: v for k, v in outcomes.items() if v[0] in ("passed", "foreign")}


def case(seed, index, bases):
    return mutate(random.Random(f"{seed}:{index}"), bases)
