"""Batch inputs without a cluster: the resume key (a changed scenario, method or setting
is a different task), a finished folder read as hostile input, one error row per bad
sweep value beside the good ones, and a summary page that survives any finished folder."""

import json
import math

import pytest
from small_case import small_carm_yaml

from drakerelax.batch.summary import batch_csv, batch_html
from drakerelax.batch.tasks import (
    TASK_FILE,
    BatchResult,
    finished_summary,
    row_of,
    task_key,
    tasks_of,
)


@pytest.fixture
def sweep(tmp_path):
    def write(values):
        path = tmp_path / "sweep.yaml"
        path.write_text(
            small_carm_yaml()
            + f"sweep: {{key: motion_law.trapezoidal.duration, values: {values}}}\n"
        )
        return path

    return write


def test_a_bad_sweep_value_is_one_error_row_beside_the_good_ones(sweep):
    tasks = tasks_of([sweep("[3.0, abc, 5.0, .nan, [1]]")])
    good = [t for t in tasks if not t.error]
    bad = [t for t in tasks if t.error]
    assert [t.value for t in good] == ["3", "5"]
    assert [t.value for t in bad] == ["abc", ".nan", "[...]"]
    for task in bad:
        assert task.error.startswith("sweep.values[") and "\n" not in task.error
        assert task.parameter == "motion_law.trapezoidal.duration"
    assert len({t.name for t in tasks}) == len(tasks)


def test_an_integer_key_with_a_fraction_is_one_error_row(tmp_path):
    path = tmp_path / "nodes.yaml"
    path.write_text(
        small_carm_yaml() + "sweep: {key: motion_law.trapezoidal.nodes, values: [9, 10.5, 13]}\n"
    )
    tasks = tasks_of([path])
    assert [(t.value, bool(t.error)) for t in tasks] == [
        ("9", False),
        ("13", False),
        ("10.5", True),
    ]
    assert "whole numbers" in tasks[2].error


def test_the_resume_key_changes_with_the_scenario_method_and_settings(sweep):
    task = tasks_of([sweep("[3.0]")])[0]
    keys = {
        task_key(task),
        task_key(task, "rubber_band"),
        task_key(task, None, 3),
        task_key(task, None, None, 5.0),
        task_key(task, None, None, None, 7.0),
        task_key(tasks_of([sweep("[3.5]")])[0]),
    }
    assert len(keys) == 6
    assert task_key(task, "minimax", 2) == task_key(tasks_of([sweep("[3.0]")])[0], "minimax", 2)


def test_a_finished_folder_counts_only_with_its_key_and_a_sound_summary(tmp_path):
    folder = tmp_path / "task"
    folder.mkdir()
    (folder / "summary.json").write_text(json.dumps({"cost": 1.5}))
    assert finished_summary(folder) == {"cost": 1.5}  # no key asked: any complete summary
    assert finished_summary(folder, "k") is None  # no task.json: run again
    (folder / TASK_FILE).write_text(json.dumps({"key": "other"}))
    assert finished_summary(folder, "k") is None  # another task's folder: run again
    (folder / TASK_FILE).write_text(json.dumps({"key": "k"}))
    assert finished_summary(folder, "k") == {"cost": 1.5}
    for text in ['{"cost": NaN}', "[" * 10_000, '{"cost": 1, "cost": 2}', "\xff", ""]:
        (folder / "summary.json").write_text(text, errors="surrogateescape")
        assert finished_summary(folder, "k") is None, text


@pytest.mark.parametrize(
    "summary",
    [{"cost": None}, {"cost": "abc"}, {"cost": [1]}, {"cost": 1e308, "units": {"x": 1}},
     {"cost": True, "feasible": "yes", "evaluations": "many", "duration_s": None}],
)  # fmt: skip
def test_the_summary_page_survives_any_finished_folder(tmp_path, summary):
    from drakerelax.batch.tasks import Task

    good = row_of(Task("a", "a.yaml", "x", "1"), "done", {"cost": 2.0, "units": "rad/s^3"})
    odd = row_of(Task("b", "b.yaml", "x", "2"), "skipped", summary)
    assert math.isnan(odd["cost"]) or odd["cost"] == summary["cost"]
    result = BatchResult(tmp_path, [good, odd])
    page = batch_html(result)
    assert "data:image/png;base64," in page and page.count("<tr") == 3
    assert batch_csv(result.rows).count("\n") == 3
