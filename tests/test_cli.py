"""The ``drakerelax`` command, run as a subprocess: bad input gives exit code 2 and a
one-line message naming the problem; a small C-arm case runs end to end and its three
files are read back and re-derived (forward kinematics, finite differences)."""

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from small_case import run_cli as run
from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.robot import models_dir


def write(tmp_path, text, name="scenario.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


GOOD = small_carm_yaml()


@pytest.mark.parametrize(
    "old, new, message",
    [
        (
            "  base_frame: base_link",
            "  base_frame: base_link\n  bogus: 1",
            r"robot\.bogus: unknown key",
        ),
        ("sample_rate_hz: 250", "sample_rate_hz: fast", r"sample_rate_hz: expected a number"),
        (
            "q_seed: [-0.454, -0.198, 0.327, -1.314, -0.471, 1.983]",
            "q_seed: [0, 0, 0]",
            r"robot\.q_seed: expected 6 values",
        ),
        (
            "acceleration_limits: [2.5, 2.5, 2.5, 7.0, 7.0, 10.0]",
            "acceleration_limits: [2.5, 2.5]",
            r"robot\.acceleration_limits: expected 6 values",
        ),
        (
            "tool_frame: xray_source",
            "tool_frame: nozzle",
            r"robot\.tool_frame: unknown frame 'nozzle'.*xray_source",
        ),
        ("distance_tolerance: 0.02", "distance_tolerance: -0.02", r"distance_tolerance.*positive"),
        ("duration: 4.0", "duration: 0", r"duration: must be positive"),
        ("isocenter: [1.7, 0.0, 1.0]", "isocenter: [6.7, 0.0, 1.0]", r"via-point 0: unreachable"),
        (
            "model: package://drakerelax/robots/carm_robot.urdf",
            "model: robots/missing.urdf",
            r"robot\.model: file not found",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line_message(tmp_path, old, new, message):
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new))
    completed = run("optimize", path, "--out", tmp_path / "out")
    assert completed.returncode == 2, completed.stderr
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1, completed.stderr
    import re

    assert re.search(message, lines[0]), lines[0]
    assert "Traceback" not in completed.stderr
    assert not (tmp_path / "out").exists()


def test_missing_scenario_file_exits_2(tmp_path):
    completed = run("optimize", tmp_path / "nope.yaml")
    assert completed.returncode == 2
    assert "not found" in completed.stderr


def test_infeasible_law_exits_1_with_violations(tmp_path):
    path = write(tmp_path, small_carm_yaml(duration=1.0))
    completed = run("optimize", path, "--iterations", "1", "--out", tmp_path / "out")
    assert completed.returncode == 1
    assert "violation: acceleration of joint_a" in completed.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["feasible"] is False and summary["violations"]


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    """The small case end to end, with the model given relative to the scenario file."""
    folder = tmp_path_factory.mktemp("small")
    (folder / "robots").mkdir()
    shutil.copy(models_dir() / "robots" / "carm_robot.urdf", folder / "robots" / "carm.urdf")
    path = write(folder, small_carm_yaml(model="robots/carm.urdf"))
    out = folder / "out"
    completed = run("optimize", path.name, "--iterations", "2", "--out", out, cwd=folder)
    return completed, path, out


def test_small_case_end_to_end(small_run):
    completed, path, out = small_run
    assert completed.returncode == 0, completed.stderr
    summary = json.loads((out / "summary.json").read_text())
    for key in [
        "scenario",
        "cost_name",
        "units",
        "initial_cost",
        "cost",
        "iterations",
        "evaluations",
        "wall_time_s",
        "history",
        "duration_s",
        "sample_rate_hz",
        "feasible",
        "violations",
    ]:
        assert key in summary, key
    assert summary["scenario"] == "small_carm" and summary["cost_name"] == "max_joint_jerk"
    assert summary["history"][0] == summary["initial_cost"]
    assert summary["cost"] <= summary["initial_cost"] and summary["feasible"] is True
    assert summary["iterations"] == 2 and len(summary["history"]) == 3


def test_trajectory_csv_rederived(small_run):
    _, path, out = small_run
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "trajectory.csv") as stream:
        rows = list(csv.reader(stream))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    scenario = dr.load_scenario(path)
    assert header == ["t"] + scenario.robot.joint_names
    rate, T = summary["sample_rate_hz"], summary["duration_s"]
    assert data.shape[0] == round(T * rate) + 1
    np.testing.assert_allclose(data[:, 0], np.arange(data.shape[0]) / rate, atol=1e-12)
    # Full precision: a third finite difference of the positions recovers the jerk.
    q = data[:, 1:]
    h = 1.0 / rate
    jerk = np.diff(q, 3, axis=0) / h**3
    assert np.max(np.abs(jerk)) == pytest.approx(summary["cost"], rel=0.05)
    # Every position within the joint limits.
    assert np.all(q >= scenario.robot.position_lower) and np.all(q <= scenario.robot.position_upper)


def test_via_points_json_rederived(small_run):
    _, path, out = small_run
    scenario = dr.load_scenario(path)
    points = json.loads((out / "via_points.json").read_text())
    assert [p["index"] for p in points] == list(range(len(scenario.volumes)))
    plant = scenario.robot.plant
    context = plant.CreateDefaultContext()
    from pydrake.common.eigen_geometry import Quaternion
    from pydrake.math import RigidTransform, RotationMatrix

    for volume, point in zip(scenario.volumes, points):
        plant.SetPositions(context, point["q"])
        X = plant.CalcRelativeTransform(context, plant.world_frame(), scenario.robot.tool_frame)
        np.testing.assert_allclose(point["position"], X.translation(), atol=1e-9)
        R = RotationMatrix(Quaternion(np.array(point["quaternion_wxyz"])))
        np.testing.assert_allclose(R.matrix(), X.rotation().matrix(), atol=1e-9)
        assert point["inside"] is True
        assert volume.contains(RigidTransform(R, np.array(point["position"])))
    times = [p["time"] for p in points]
    assert times[0] == 0.0 and times[-1] == pytest.approx(scenario.motion_law.duration)
    assert np.all(np.diff(times) > 0)


def test_show_expands_shorthand_and_loads_again(tmp_path):
    path = write(tmp_path, GOOD)
    completed = run("show", path)
    assert completed.returncode == 0, completed.stderr
    assert "cone_arc" not in completed.stdout
    assert completed.stdout.count("truncated_cone:") == 7
    again = dr.scenario_from_yaml(completed.stdout)
    original = dr.scenario_from_yaml(GOOD)
    for a, b in zip(original.volumes, again.volumes):
        np.testing.assert_allclose(
            a.nominal_pose.GetAsMatrix4(), b.nominal_pose.GetAsMatrix4(), atol=1e-12
        )


def test_console_script_is_installed():
    script = Path(sys.executable).with_name("drakerelax")
    assert script.exists()
    completed = subprocess.run([str(script), "--help"], capture_output=True, text=True)
    assert completed.returncode == 0 and "demo" in completed.stdout


def test_bundled_models_load_from_any_folder(tmp_path):
    code = (
        "import drakerelax as dr; s = dr.load_scenario(dr.bundled_scenario('carm_case_b')); "
        "print(len(s.volumes), s.robot.joint_names[0])"
    )
    completed = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300
    )
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.split() == ["21", "joint_a1"]


def test_outputs_are_written_with_the_usual_permissions(small_run):
    import os
    import stat

    _, _, out = small_run
    umask = os.umask(0)
    os.umask(umask)
    for name in ["summary.json", "trajectory.csv", "via_points.json"]:
        mode = stat.S_IMODE(os.stat(out / name).st_mode)
        assert mode == 0o666 & ~umask, (name, oct(mode))
    assert not list(out.glob(".*.tmp"))  # no temporary file left behind
