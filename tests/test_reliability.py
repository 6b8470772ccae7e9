"""Reliability (issues 13 and 16): one-line errors at the boundary, bounded work, strict
JSON, a cone's roll as DESIGN.md defines it, interrupted and killed runs that lose
nothing, reproducible outputs. The fuzz suite is tests/test_fuzz.py; regressions of
what it found are named ``test_fuzz_found_*`` here."""

import json
import math
import os
import random
import re
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.io import files as io_files
from drakerelax.io import recover, strict_json
from drakerelax.limits import MAX_VOLUMES
from drakerelax.robot import models_dir

CLI = [sys.executable, "-m", "drakerelax"]
MODELS = models_dir() / "robots"


def rejected(text, match, tmp_path=None):
    """Load ``text`` (str or bytes) as a scenario file; assert a one-line rejection."""
    folder = tmp_path or Path(os.environ.get("TMPDIR", "/tmp"))
    path = folder / f"scenario-{random.random()}.yaml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8", "surrogatepass"))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # no numpy warning before a rejection either
            with pytest.raises(dr.DrakeRelaxError, match=match) as info:
                dr.load_scenario(path)
    finally:
        path.unlink()
    message = str(info.value)
    assert "\n" not in message and len(message) <= 500, message
    return message


SMALL = small_carm_yaml()


# -- YAML ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    "text, match",
    [
        ("name: [1\n", "not valid YAML"),
        (SMALL.replace("  base_frame", "\tbase_frame"), "not valid YAML.*tab"),
        (SMALL + "---\nname: again\n", "not valid YAML.*document"),
        ("%YAML 2.0\n---\n" + SMALL, "not valid YAML.*incompatible"),
        (SMALL.replace("name: small_carm", "name: *nowhere"), "undefined alias"),
        (SMALL.replace("name: small_carm", "name: !custom x"), "tag '!custom' is not allowed"),
        (
            SMALL.replace("name: small_carm", "name: !!python/object/apply:os.system ['true']"),
            "tag .*python/object/apply.* is not allowed",
        ),
        (SMALL.replace("cost:", "\x00cost:"), "NUL"),
        (SMALL.encode("utf-16"), "UTF-16"),
        (("é" + SMALL).encode("latin-1"), "not UTF-8"),
        ("", "empty"),
        (SMALL.replace("name: small_carm", '"a\\nb": 1'), "unknown key"),
        (SMALL.replace("name: small_carm", "- 1"), "not valid YAML"),
    ],
    ids=[
        "syntax", "tab", "two-documents", "yaml-2.0", "undefined-alias", "custom-tag",
        "python-tag", "nul", "utf-16", "latin-1", "empty", "newline-key", "list-root",
    ],
)  # fmt: skip
def test_yaml_problems_are_one_line_errors(tmp_path, text, match):
    rejected(text, match, tmp_path)


def test_duplicate_key_is_an_error_naming_it(tmp_path):
    text = SMALL.replace("  tool_frame: xray_source", "  tool_frame: xray_source\n  tool_frame: x")
    assert rejected(text, "duplicate key", tmp_path).startswith("robot.tool_frame: duplicate key")
    rejected(SMALL + "cost: max_joint_jerk\n", r"^cost: duplicate key", tmp_path)


def test_alias_bomb_is_rejected_after_bounded_work_with_a_short_message(tmp_path, monkeypatch):
    from drakerelax.scenario import yaml_checks

    bomb = '_l0: &l0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    for i in range(1, 12):
        bomb += f"_l{i}: &l{i} [" + ",".join([f"*l{i - 1}"] * 9) + "]\n"
    visits = []
    real = yaml_checks._Reader.read
    monkeypatch.setattr(
        yaml_checks._Reader, "read", lambda self, *a: visits.append(1) or real(self, *a)
    )
    for tail in ("robot: {q_seed: *l11}\n", "path: *l11\n", "bogus: *l11\n"):
        visits.clear()
        rejected(bomb + tail, ".", tmp_path)
        # 9**12 nodes expanded; the reader stops at its bound, whatever the machine's speed.
        assert len(visits) <= yaml_checks.MAX_YAML_NODES + 1


def test_merge_keys_and_private_root_keys_work(tmp_path):
    text = SMALL.replace(
        "robot:\n",
        "_arm: &arm {base_frame: base_link, tool_frame: xray_source}\nrobot:\n  <<: *arm\n",
    ).replace("  base_frame: base_link\n  tool_frame: xray_source\n", "")
    path = tmp_path / "s.yaml"
    path.write_text(text)
    assert dr.load_scenario(path).robot.tool_frame.name() == "xray_source"


def test_messages_quote_at_most_about_100_characters_of_a_value(tmp_path):
    message = rejected(SMALL.replace("cost: max_joint_jerk", "cost: [" + "x" * 5000 + "]"), "cost")
    assert len(message) < 250
    long_key = "k" * 900  # YAML allows simple keys up to 1024 characters
    assert len(rejected(SMALL + f"{long_key}: 1\n", "unknown key", tmp_path)) < 300


def test_scenario_is_parsed_once(monkeypatch):
    import yaml

    from drakerelax.scenario import yaml_checks

    calls = []
    real = yaml_checks._Loader.get_single_node
    monkeypatch.setattr(
        yaml_checks._Loader, "get_single_node", lambda self: calls.append(1) or real(self)
    )
    monkeypatch.setattr(yaml, "load", lambda *a, **k: pytest.fail("parsed a second time"))
    dr.scenario_from_yaml(SMALL)
    assert calls == [1]


# -- numbers and vectors --------------------------------------------------------------
@pytest.mark.parametrize(
    "old, new, match",
    [
        ("radius: 0.75", "radius: .nan", r"path\[0\]\.cone_arc\.radius: must be a finite"),
        ("radius: 0.75", "radius: 1e308", r"radius: must be within"),
        ("step_deg: 10", "step_deg: -.inf", r"step_deg: must be a finite"),
        ("start_deg: -30", "start_deg: -9223372036854775808", "start_deg: must be within"),
        ("radius: 0.75", "radius: abc", "radius: expected a number, got 'abc'"),
        ("isocenter: [1.7, 0.0, 1.0]", "isocenter: [1.7, 0]", r"cone_arc\.isocenter: expected 3"),
        (
            "      radius: 0.75",
            "      zero_direction: [0, -1]\n      radius: 0.75",
            r"cone_arc\.zero_direction: expected 3",
        ),  # fmt: skip
        ("sample_rate_hz: 250", "sample_rate_hz: 1e300", "sample_rate_hz: must be within"),
    ],
)
def test_numbers_are_finite_and_vectors_checked(tmp_path, old, new, match):
    assert old in SMALL
    rejected(SMALL.replace(old, new), match, tmp_path)


def test_tiny_acceleration_limits_are_rejected_not_written_as_infinity(tmp_path):
    text = SMALL.replace("[2.5, 2.5, 2.5, 7.0, 7.0, 10.0]", "[5.0e-324, 2.5, 2.5, 7.0, 7.0, 10.0]")
    rejected(text, r"robot\.acceleration_limits: .*at least", tmp_path)


def test_strict_json_writes_null_with_a_reason():
    text = strict_json({"min_duration_s": math.inf, "cost": 1.0, "history": [1.0, math.nan]})
    data = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict JSON: {c}"))
    assert data["min_duration_s"] is None and data["history"] == [1.0, None]
    assert "unbounded" in data["null_reasons"]["min_duration_s"]


# -- bounded work -----------------------------------------------------------------------
def test_arc_count_is_checked_before_expanding(tmp_path, monkeypatch):
    from drakerelax.scenario import shorthands

    built = []
    real = shorthands.PathEntry
    monkeypatch.setattr(shorthands, "PathEntry", lambda **k: built.append(1) or real(**k))
    rejected(
        SMALL.replace("step_deg: 10", "step_deg: 1e-9"), f"{MAX_VOLUMES:,} via-volumes", tmp_path
    )
    assert built == []  # 6e10 entries asked for; not one made


@pytest.mark.parametrize(
    "old, new, match",
    [
        ("sample_rate_hz: 250", "sample_rate_hz: 1e6", "samples per trajectory"),
        ("nodes: 11}", "nodes: 100000}", r"trapezoidal\.nodes: must be an integer from 3"),
    ],
)
def test_work_limits(tmp_path, old, new, match):
    rejected(SMALL.replace(old, new), match, tmp_path)


def test_scenario_file_size_limit(tmp_path):
    rejected(SMALL + "#" * (10 * 1024 * 1024), "limited to", tmp_path)


def _calls_to_load(text):
    """Python and C function calls made while ``text`` is loaded: work, not wall time."""
    count = [0]

    def profile(frame, event, arg):
        if event in ("call", "c_call"):
            count[0] += 1

    sys.setprofile(profile)
    try:
        scenario = dr.scenario_from_yaml(text)
    finally:
        sys.setprofile(None)
    return scenario, count[0]


def test_largest_accepted_arc_loads_in_work_proportional_to_its_size():
    dr.scenario_from_yaml(SMALL)  # imports and the robot model's caches warm

    def arc(count):
        return SMALL.replace("step_deg: 10", f"step_deg: {60 / (count - 1):.12f}")

    _, calls_100 = _calls_to_load(arc(100))
    _, calls_1000 = _calls_to_load(arc(1000))
    largest, calls_largest = _calls_to_load(arc(MAX_VOLUMES - 1))
    assert len(largest.volumes) == MAX_VOLUMES - 1
    per_volume_small = (calls_1000 - calls_100) / 900
    per_volume_large = (calls_largest - calls_1000) / (MAX_VOLUMES - 1 - 1000)
    # Linear: the last 9,000 volumes cost each what the 900 before them did (≈ 170 calls).
    assert per_volume_large <= 1.25 * per_volume_small, (per_volume_small, per_volume_large)


# -- model files --------------------------------------------------------------------------
def _with_model(tmp_path, urdf_text, name="robot.urdf"):
    (tmp_path / name).write_text(urdf_text)
    return SMALL.replace("package://drakerelax/robots/carm_robot.urdf", name)


CARM = (MODELS / "carm_robot.urdf").read_text()


def test_model_must_be_urdf_sdf_or_xml_and_its_contents_are_never_printed(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("top secret contents\n")
    message = rejected(
        SMALL.replace("package://drakerelax/robots/carm_robot.urdf", str(secret)),
        r"not a model file \(accepted: \.urdf, \.sdf, \.xml, \.xacro\)",
        tmp_path,
    )
    assert "top secret" not in message
    (tmp_path / "bad.urdf").write_text("top secret <robot")
    message = rejected(_with_model(tmp_path, "top secret <robot", "bad.urdf"), "XML", tmp_path)
    assert "top secret" not in message


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda t: re.sub(r'xyz="[^"]*"', 'xyz="1e308 -1e308 nan"', t, count=1), "finite"),
        (
            lambda t: re.sub(r'lower="[^"]*" upper="[^"]*"', 'lower="3" upper="-3"', t, count=1),
            "lower limit above the upper",
        ),
    ],
)
def test_model_numbers_are_validated(tmp_path, edit, match):
    edited = edit(CARM)
    assert edited != CARM
    rejected(_with_model(tmp_path, edited), match, tmp_path)


def test_fuzz_found_negative_velocity_limit_aborts_drake(tmp_path):
    # Drake asserts (SIGABRT, the whole process) on a negative velocity limit.
    edited = CARM.replace('velocity="', 'velocity="-', 1)
    rejected(_with_model(tmp_path, edited), "velocity must not be negative", tmp_path)


def test_fuzz_found_two_number_rpy_escapes_as_value_error(tmp_path):
    # Drake's URDF parser raised a bare ValueError ("Expected 3 values for attribute rpy").
    edited = re.sub(r'rpy="[^"]*"', 'rpy="1 2"', CARM, count=1)
    rejected(_with_model(tmp_path, edited), "rpy needs 3 numbers", tmp_path)


@pytest.mark.parametrize(
    "model, match",
    [
        ("x" * 5000 + ".urdf", "cannot open|not found"),
        ("a/" * 3000 + "b.urdf", "cannot open|not found"),
        ("no\\0pe.urdf", "cannot open|not found"),
    ],
)
def test_odd_model_paths(tmp_path, model, match):
    rejected(
        SMALL.replace("package://drakerelax/robots/carm_robot.urdf", f'"{model}"'), match, tmp_path
    )


# -- the cone's roll, re-derived from DESIGN.md ---------------------------------------------
def _rodrigues(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _design_pose(apex, p, x_hint, off_apex, roll):
    """R by DESIGN.md: z within ``off_apex`` rad of the apex direction from p, x the
    projection of x_hint onto the plane ⟂ R's own z, turned by ``roll`` about z."""
    z0 = (apex - p) / np.linalg.norm(apex - p)
    side = np.cross(z0, [0.3, 0.7, 0.2])
    z = _rodrigues(side, off_apex) @ z0
    x = x_hint - np.dot(x_hint, z) * z
    x /= np.linalg.norm(x)
    x = _rodrigues(z, roll) @ x
    R = np.column_stack([x, np.cross(z, x), z])
    return RigidTransform(RotationMatrix(R), p)


@pytest.mark.parametrize("beta_deg", [0.0, 2.0])
def test_cone_roll_just_off_the_apex_follows_design(beta_deg):
    apex = np.array([1.7, 0.0, 1.0])
    cone = dr.TruncatedCone(apex, [1.7, 0.0, 0.25], 0.02, 6.0, [1, 0, 0], beta_deg)
    rng = np.random.default_rng(16)
    beta, tol = math.radians(beta_deg), 1e-4
    for _ in range(200):
        tilt = rng.uniform(0, math.radians(5))
        w = rng.normal(size=2)
        w = tilt * w / np.linalg.norm(w)
        direction = _rodrigues([1, 0, 0], w[0]) @ _rodrigues([0, 1, 0], w[1]) @ [0, 0, -1.0]
        p = apex + 0.75 * direction
        off = rng.uniform(2e-5, 9e-5)  # inside the 1e-4 rad gaze tolerance
        sign = rng.choice([-1, 1])
        assert cone.contains(_design_pose(apex, p, np.array([1.0, 0, 0]), off, sign * beta))
        inside = sign * (beta + 0.5 * tol)
        outside = sign * (beta + 3 * tol)
        assert cone.contains(_design_pose(apex, p, np.array([1.0, 0, 0]), off, inside))
        assert not cone.contains(_design_pose(apex, p, np.array([1.0, 0, 0]), off, outside))


# -- the command line -----------------------------------------------------------------------
def run(*args, **kwargs):
    return subprocess.run(
        [*CLI, *map(str, args)], capture_output=True, text=True, timeout=300, **kwargs
    )


@pytest.mark.parametrize(
    "args, match",
    [
        (["optimize", "S", "--iterations", "abc"], "invalid int value"),
        (["optimize", "S", "--time-budget", "nan"], "--time-budget: must be a positive"),
        (["optimize", "S", "--iterations", "-1"], "--iterations: must be"),
        (["optimize", "x" * 5000 + ".yaml"], "error"),
        (["nonsense"], "invalid choice"),
    ],
)
def test_cli_bad_arguments_are_one_line_exit_2(tmp_path, capsys, args, match):
    from drakerelax.cli import main

    scenario = tmp_path / "s.yaml"
    scenario.write_text(SMALL)
    args = [str(scenario) if a == "S" else a for a in args]
    if args[0] == "optimize":
        args += ["--out", str(tmp_path / "out")]
    try:
        code = main(args)
    except SystemExit as exit:
        code = exit.code
    assert code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and match in lines[0], lines


def test_cli_debug_shows_the_traceback(tmp_path):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(SMALL.replace("radius: 0.75", "radius: -1"))
    completed = run("--debug", "optimize", scenario, "--out", tmp_path / "out")
    assert completed.returncode == 2
    assert "Traceback" in completed.stderr
    assert completed.stderr.strip().splitlines()[-1].startswith("drakerelax: error: path[0]")


def test_ctrl_c_during_start_up_exits_130_quietly(tmp_path):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(SMALL)
    exe = Path(sys.executable).parent / "drakerelax"
    process = subprocess.Popen(
        [exe, "optimize", scenario, "--out", tmp_path / "out"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(0.4)  # inside the imports (≈ 1.5 s)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr


def _start_long_run(tmp_path, scenario_text=SMALL):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(scenario_text)
    return subprocess.Popen(
        [*CLI, "optimize", scenario, "--method", "rubber_band", "--iterations", "200",
         "--out", tmp_path / "out"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def _readable(stream):
    import select

    return bool(select.select([stream], [], [], 0)[0])


def _wait_for_search(process, out, timeout=120):
    """Wait until the search is running (its first progress line on stderr)."""
    os.set_blocking(process.stderr.fileno(), False)
    started, seen = time.time(), ""
    while time.time() - started < timeout:
        chunk = os.read(process.stderr.fileno(), 65536) if _readable(process.stderr) else b""
        seen += chunk.decode(errors="replace")
        if "it" in seen and ("cost" in seen or "1/" in seen or "iteration" in seen):
            return seen
        if process.poll() is not None:
            pytest.fail(f"run ended early: {seen}")
        time.sleep(0.05)
    pytest.fail(f"no progress line: {seen}")


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_sigterm_and_ctrl_c_save_the_best_result(tmp_path, signum):
    process = _start_long_run(tmp_path)
    seen = _wait_for_search(process, tmp_path / "out")
    time.sleep(0.3)
    process.send_signal(signum)
    process.wait(timeout=120)
    os.set_blocking(process.stderr.fileno(), True)
    seen += process.stderr.read() or ""
    assert process.returncode in (0, 1), seen
    assert (
        f"interrupted ({signal.Signals(signum).name}): the best result found so far was saved"
        in seen
    )
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["stopped_by"] == "interrupted"
    assert summary["cost"] <= summary["initial_cost"]


def test_second_run_into_the_same_out_gets_a_clear_error(tmp_path):
    out = tmp_path / "out"
    holder = subprocess.Popen(
        [sys.executable, "-c",
         "import sys, time; from drakerelax.io import output_lock\n"
         f"with output_lock({str(out)!r}):\n print('locked', flush=True); time.sleep(60)"],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert holder.stdout.readline().strip() == "locked"
        scenario = tmp_path / "s.yaml"
        scenario.write_text(SMALL)
        completed = run("optimize", scenario, "--out", out)
        assert completed.returncode == 2
        assert f"pid {holder.pid}" in completed.stderr
        assert "another drakerelax run" in completed.stderr
        assert len(completed.stderr.strip().splitlines()) == 1
    finally:
        holder.kill()
        holder.wait()


# -- sets of files ------------------------------------------------------------------------------
def _state(folder, names=("a.txt", "b.txt", "c.txt")):
    return tuple((folder / n).read_text() if (folder / n).exists() else None for n in names)


def test_a_set_of_files_is_all_old_or_all_new_at_every_crash_point(tmp_path, monkeypatch):
    old = {"a.txt": "old a", "b.txt": "old b", "c.txt": "old c"}
    new = {"a.txt": "new a", "b.txt": "new b", "c.txt": "new c"}
    real_replace, real_unlink = os.replace, os.unlink

    class Crash(BaseException):
        pass

    for crash_at in range(12):
        folder = tmp_path / f"f{crash_at}"
        io_files.write_set(folder, old)
        calls = {"n": 0}

        def counting(fn, calls=calls, crash_at=crash_at):
            def wrapped(*args, **kwargs):
                calls["n"] += 1
                if calls["n"] == crash_at:
                    raise Crash
                return fn(*args, **kwargs)

            return wrapped

        monkeypatch.setattr(os, "replace", counting(real_replace))
        monkeypatch.setattr(os, "unlink", counting(real_unlink))
        try:
            io_files.write_set(folder, new)
        except Crash:
            pass
        finally:
            monkeypatch.setattr(os, "replace", real_replace)
            monkeypatch.setattr(os, "unlink", real_unlink)
        journal = (folder / io_files.JOURNAL).exists()
        if not journal:
            assert _state(folder) in (tuple(old.values()), tuple(new.values())), crash_at
        recover(folder)
        state = _state(folder)
        assert state in (tuple(old.values()), tuple(new.values())), (crash_at, state)
        assert journal <= (state == tuple(new.values()))
        assert not list(folder.glob(".*.tmp"))


def test_stale_temporary_files_are_cleaned_on_the_next_write(tmp_path):
    (tmp_path / ".summary.json.abc123.tmp").write_text("half")
    io_files.write_set(tmp_path, {"summary.json": "{}"})
    assert not list(tmp_path.glob(".*.tmp"))


# -- SIGKILL at random moments --------------------------------------------------------------------
def _output_set(out):
    names = ("trajectory.csv", "via_points.json", "summary.json")
    if not all((out / n).exists() for n in names):
        return None
    summary = json.loads((out / "summary.json").read_text())
    summary.pop("wall_time_s", None)
    return (out / names[0]).read_text(), (out / names[1]).read_text(), json.dumps(summary)


def test_sigkill_at_random_moments_leaves_a_complete_old_or_new_set(tmp_path):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(SMALL)
    out = tmp_path / "out"

    def command(iterations):
        return [*CLI, "optimize", str(scenario), "--method", "rubber_band",
                "--iterations", str(iterations), "--out", str(out)]  # fmt: skip

    references, durations = {}, {}
    for iterations in (0, 1):
        started = time.perf_counter()
        subprocess.run(command(iterations), check=True, capture_output=True, timeout=300)
        durations[iterations] = time.perf_counter() - started
        references[iterations] = _output_set(out)
    assert references[0] != references[1]
    rng = random.Random(13)
    kills, mid_commit, completed_runs = 0, 0, 0
    current = 1
    for _ in range(int(os.environ.get("DRAKERELAX_KILLS", "20"))):
        target = 1 - current
        process = subprocess.Popen(
            command(target), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        time.sleep(rng.uniform(0.0, 1.1 * durations[target]))
        process.kill()
        process.wait()
        kills += 1
        if (out / io_files.JOURNAL).exists():
            mid_commit += 1
        else:
            assert _output_set(out) in (references[0], references[1])
        recover(out)  # what the next run does first
        state = _output_set(out)
        assert state in (references[0], references[1]), "partial or mixed output set"
        assert not list(out.glob(".*.tmp"))
        if state == references[target]:
            completed_runs += 1
            current = target
    print(f"kills: {kills}, mid-commit: {mid_commit}, new set committed: {completed_runs}")
    assert kills >= 20


# -- reproducible -------------------------------------------------------------------------------
@pytest.mark.parametrize("method", ["rubber_band", "global"])
def test_same_command_twice_gives_identical_files(tmp_path, method):
    text = SMALL
    if method == "global":
        text = SMALL.replace(
            "optimizer: {iterations: 2, initial_step: 0.25}",
            "optimizer: {method: global, global_search: {strategy: restarts, restarts: 1, "
            "max_evaluations: 300}}",
        )
        assert text != SMALL
    scenario = tmp_path / "s.yaml"
    scenario.write_text(text)
    outputs = []
    for k in range(2):
        out = tmp_path / f"out{k}"
        args = ["optimize", scenario, "--out", out]
        if method == "rubber_band":
            args += ["--method", "rubber_band"]
        completed = run(*args)
        assert completed.returncode in (0, 1), completed.stderr
        outputs.append(out)
    a, b = outputs
    for name in ("trajectory.csv", "via_points.json"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    summaries = [json.loads((o / "summary.json").read_text()) for o in outputs]
    for s in summaries:
        s.pop("wall_time_s")
    assert summaries[0] == summaries[1]
