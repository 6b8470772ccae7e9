"""Batch runs on a 2-worker LocalCluster: a sweep of four durations of the small C-arm
arc, one of them bad; the summary against the folders; resuming; a sequential re-run."""

import csv
import json
import math

import pytest
from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.batch import batch, tasks_of
from drakerelax.cli import main
from drakerelax.errors import ScenarioError
from drakerelax.scenario import parse_spec
from drakerelax.scenario.build import sweep_variants

SWEEP = """
sweep:
  key: motion_law.trapezoidal.duration
  values: [3.0, 4.0, 5.0, -1.0]
"""


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("batch") / "small_sweep.yaml"
    path.write_text(small_carm_yaml() + SWEEP)
    return path


def _rows(out):
    with open(out / "batch.csv") as stream:
        return list(csv.DictReader(stream))


def test_four_tasks_one_bad_then_resume(sweep_file, tmp_path):
    from distributed import LocalCluster

    out = tmp_path / "out"
    with LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster:
        from distributed import Client

        with Client(cluster) as client:
            result = batch([sweep_file], out, client=client, method="rubber_band", iterations=1)
    assert [r["status"] for r in result.rows] == ["done", "done", "done", "error"]
    folders = sorted(p.name for p in out.iterdir() if p.is_dir())
    assert len(folders) == 3
    bad = result.rows[3]
    assert "duration" in bad["error"] and "\n" not in bad["error"]
    rows = _rows(out)
    assert len(rows) == 4 and [r["status"] for r in rows].count("error") == 1
    for row in rows[:3]:
        folder = out / row["task"]
        summary = json.loads((folder / "summary.json").read_text())
        assert float(row["cost"]) == summary["cost"]
        assert float(row["duration_s"]) == summary["duration_s"] == float(row["value"])
        assert (row["feasible"] == "True") == summary["feasible"]
        assert (folder / "trajectory.csv").is_file() and (folder / "via_points.json").is_file()
        assert (
            dr.load_scenario(folder / "scenario.yaml").motion_law.duration == summary["duration_s"]
        )
    page = (out / "batch.html").read_text()
    assert "data:image/png;base64," in page and "<table>" in page and "http" not in page
    # Identical to a sequential run in this process.
    first = out / rows[0]["task"]
    alone = dr.optimize(dr.load_scenario(first / "scenario.yaml"), "rubber_band", iterations=1)
    assert alone.trajectory_csv() == (first / "trajectory.csv").read_text()
    # Resume (the command line, its own 2-worker cluster): the 3 are skipped, untouched.
    stamps = {f: (out / f / "summary.json").stat().st_mtime_ns for f in folders}
    code = main(
        ["batch", str(sweep_file), "--out", str(out), "--workers", "2", "--quiet",
         "--method", "rubber_band", "--iterations", "1"]
    )  # fmt: skip
    assert code == 1  # the bad task fails again
    assert [r["status"] for r in _rows(out)] == ["skipped", "skipped", "skipped", "error"]
    assert stamps == {f: (out / f / "summary.json").stat().st_mtime_ns for f in folders}
    assert [float(r["cost"]) for r in _rows(out)[:3]] == [float(r["cost"]) for r in rows[:3]]


def test_a_sweep_expands_into_one_task_per_value(sweep_file):
    tasks = tasks_of([sweep_file])
    assert [t.value for t in tasks] == ["3", "4", "5", "-1"]
    assert len({t.name for t in tasks}) == 4
    assert all(t.parameter == "motion_law.trapezoidal.duration" for t in tasks)
    assert "sweep" not in tasks[0].text.split("\nsweep")[0] or "sweep: null" not in tasks[0].text


def test_vectors_sweep_base_positions():
    spec = parse_spec(
        small_carm_yaml() + "sweep: {key: robot.base_position, vectors: [[0, 0, 0], [0.1, 0, 0]]}\n"
    )
    variants = sweep_variants(spec)
    assert [v.robot.base_position for _, v in variants] == [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]]
    assert variants[1][0] == "robot.base_position=[0.1,0,0]"
    assert all(v.sweep is None for _, v in variants)


@pytest.mark.parametrize(
    "sweep, message",
    [
        ("{key: motion_law.trapezoidal.length, values: [1]}", "has no key 'length'"),
        ("{key: robot.base_position, values: [1]}", "sweep.vectors: needed"),
        ("{key: motion_law.trapezoidal.duration, vectors: [[1]]}", "sweep.values: needed"),
        ("{key: 'path[3].cone_arc.radius', values: [1]}", "no entry [3]"),
        ("{values: [1]}", "sweep.key: missing"),
    ],
)
def test_bad_sweeps_are_one_line_errors(sweep, message):
    with pytest.raises(ScenarioError, match=message.replace("[", r"\[").replace("]", r"\]")):
        dr.scenario_from_yaml(small_carm_yaml() + f"sweep: {sweep}\n")


def test_a_file_that_cannot_be_read_is_a_failed_task(tmp_path):
    tasks = tasks_of([tmp_path / "missing.yaml"])
    assert len(tasks) == 1 and "not found" in tasks[0].error
    result = batch([tmp_path / "missing.yaml"], tmp_path / "out")  # no cluster is started
    assert result.rows[0]["status"] == "error" and result.workers == 0
    assert math.isnan(result.rows[0]["cost"])
