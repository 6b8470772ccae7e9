"""drakerelax.testing and its pytest plugin: a saved result is re-derived from its files
and the robot model; corrupted files fail with messages naming joint, time, value and
limit; the README's example suite runs in a temporary project through the plugin."""

import json
import re
import shutil
import subprocess
import sys
import textwrap
import unittest

import numpy as np
import pytest
from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.testing import check_result, read_trajectory_csv


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """The small C-arm case, one iteration, saved: (scenario file, out folder)."""
    folder = tmp_path_factory.mktemp("saved")
    path = folder / "small.yaml"
    path.write_text(small_carm_yaml())
    result = dr.optimize(dr.load_scenario(path), iterations=1)
    assert result.feasible
    result.save(folder / "good")
    return path, folder / "good"


def corrupted_copy(saved_dir, target, row=500, joint=4, delta=0.01):
    """A copy of a saved result whose trajectory.csv has one position changed by delta."""
    shutil.copytree(saved_dir, target)
    lines = (target / "trajectory.csv").read_text().splitlines()
    fields = lines[row + 1].split(",")
    fields[joint] = repr(float(fields[joint]) + delta)
    lines[row + 1] = ",".join(fields)
    (target / "trajectory.csv").write_text("\n".join(lines) + "\n")
    return float(fields[0])


def test_a_saved_result_checks_out(saved):
    path, out = saved
    report = check_result(path, out)
    assert report.ok, str(report)
    report.assert_feasible()
    report.assert_inside()
    summary = json.loads((out / "summary.json").read_text())
    assert report.cost == pytest.approx(summary["cost"], rel=0.02)
    report.assert_cost_at_most(summary["cost"] * 1.001)
    assert all(v.inside for v in report.via_points) and len(report.via_points) == 7
    assert any("no environment" in n for n in report.notes)


def test_finite_differences_are_the_derivatives(saved):
    # Independent of the checker: the analytic trajectory against the CSV's differences.
    path, out = saved
    report = check_result(path, out)
    scenario = dr.load_scenario(path)
    result = dr.optimize(scenario, iterations=1)
    _, qd, qdd, _ = result.trajectory.evaluate(report.t)
    inner = slice(2, -2)
    assert np.max(np.abs(report.qd[inner] - qd[inner])) < 1e-3
    assert np.max(np.abs(report.qdd[inner] - qdd[inner])) < 5e-2


def test_a_corrupted_trajectory_fails_naming_joint_time_value_and_limit(saved, tmp_path):
    path, out = saved
    t = corrupted_copy(out, tmp_path / "bad")
    report = check_result(path, tmp_path / "bad")
    assert not report.ok
    with pytest.raises(AssertionError) as failure:
        report.assert_feasible()
    message = str(failure.value)
    # delta / h² = 0.01 * 250² = 625 rad/s² on joint_a4 (limit 7 rad/s²), at the row.
    match = re.search(
        r"acceleration of joint_a4 at t = ([\d.]+) s: (-?[\d.]+) rad/s\^2 beyond limit (-?[\d.]+)",
        message,
    )
    assert match, message
    assert float(match.group(1)) == pytest.approx(t, abs=0.005)
    assert abs(float(match.group(2))) > 300 and abs(float(match.group(3))) == 7.0
    # The reported cost no longer matches the file either.
    with pytest.raises(AssertionError, match=r"max_joint_jerk re-derived .* summary.json reports"):
        report.assert_cost_at_most(1e9)


def test_a_moved_via_point_fails_assert_inside(saved, tmp_path):
    path, out = saved
    shutil.copytree(out, tmp_path / "moved")
    points = json.loads((out / "via_points.json").read_text())
    points[3]["q"][0] += 0.05
    (tmp_path / "moved" / "via_points.json").write_text(json.dumps(points))
    report = check_result(path, tmp_path / "moved")
    with pytest.raises(AssertionError, match=r"via-point 3 at t = [\d.]+ s: outside its truncated"):
        report.assert_inside()
    with pytest.raises(AssertionError, match=r"via-point 3: trajectory.csv has joint_a1"):
        report.assert_inside()
    report.assert_feasible()  # the trajectory itself is untouched


def test_cost_limit_message(saved):
    path, out = saved
    report = check_result(path, out)
    with pytest.raises(AssertionError) as failure:
        report.assert_cost_at_most(0.1)
    assert re.search(
        r"max_joint_jerk re-derived from trajectory.csv: [\d.]+ rad/s\^3 \(joint_a\d at t = "
        r"[\d.]+ s\) beyond limit 0.1",
        str(failure.value),
    ), str(failure.value)


def test_clearance_is_skipped_without_environment(saved):
    path, out = saved
    with pytest.raises(unittest.SkipTest, match="no environment"):
        check_result(path, out).assert_clearance()


def test_a_file_of_another_robot_is_refused(saved, tmp_path):
    path, out = saved
    shutil.copytree(out, tmp_path / "other")
    csv_path = tmp_path / "other" / "trajectory.csv"
    text = csv_path.read_text()
    csv_path.write_text(text.replace("joint_a1", "shoulder_pan_joint", 1))
    with pytest.raises(AssertionError, match="not the model's"):
        check_result(path, tmp_path / "other")


def test_cli_check_exit_codes(saved, tmp_path):
    path, out = saved
    corrupted_copy(out, tmp_path / "bad")
    good = subprocess.run(
        [sys.executable, "-m", "drakerelax", "check", str(path), str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert good.returncode == 0, good.stdout + good.stderr
    assert ": ok" in good.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "drakerelax", "check", str(path), str(tmp_path / "bad")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert bad.returncode == 1
    assert re.search(r"acceleration of joint_a4 at t = [\d.]+ s: .* beyond limit", bad.stdout)
    missing = subprocess.run(
        [sys.executable, "-m", "drakerelax", "check", str(path), str(tmp_path / "none")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert missing.returncode == 2 and len(missing.stderr.strip().splitlines()) == 1


#: The README's example suite, as a user would keep it in their own project.
EXAMPLE_SUITE = """
import pytest

TASKS = [("small.yaml", "results/good"), ("small.yaml", "results/corrupted")]


@pytest.mark.parametrize("scenario, out_dir", TASKS)
def test_task_still_fits(drakerelax_check, scenario, out_dir):
    report = drakerelax_check(scenario, out_dir)
    report.assert_feasible()
    report.assert_inside()
    report.assert_cost_at_most(0.5)


def test_clearance(drakerelax_check):
    drakerelax_check("small.yaml", "results/good").assert_clearance()
"""


def test_example_suite_runs_through_the_plugin(saved, tmp_path):
    path, out = saved
    project = tmp_path / "project"
    (project / "results").mkdir(parents=True)
    shutil.copy(path, project / "small.yaml")
    shutil.copytree(out, project / "results" / "good")
    t = corrupted_copy(out, project / "results" / "corrupted")
    (project / "test_tasks.py").write_text(textwrap.dedent(EXAMPLE_SUITE))
    completed = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-rfs", "-p", "no:cacheprovider", "test_tasks.py"],
        cwd=project,
        capture_output=True,
        text=True,
        timeout=600,
    )
    output = completed.stdout + completed.stderr
    assert completed.returncode == 1, output  # one test fails: the corrupted file
    assert "1 failed, 1 passed, 1 skipped" in output, output
    assert "FAILED test_tasks.py::test_task_still_fits[small.yaml-results/corrupted]" in output
    match = re.search(r"acceleration of joint_a4 at t = ([\d.]+) s: .* beyond limit 7", output)
    assert match and float(match.group(1)) == pytest.approx(t, abs=0.005), output
    assert "clearance: not checked (the scenario has no environment)" in output


def test_read_trajectory_csv_of_a_program(tmp_path):
    (tmp_path / "trajectory.csv").write_text(
        "t,a,b,segment\n0.0,1,2,approach\n0.004,1,2,approach\n0.008,1,2,motion\n"
    )
    names, t, q, segment = read_trajectory_csv(tmp_path / "trajectory.csv")
    assert names == ["a", "b"] and segment == ["approach", "approach", "motion"]
    assert q.shape == (3, 2) and t[-1] == 0.008
