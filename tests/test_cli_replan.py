"""``drakerelax optimize --start`` and ``drakerelax replan`` as subprocesses: a saved
result continues, under its own and under a changed scenario (files read back)."""

import json

import numpy as np
from small_case import run_cli as run
from small_case import small_carm_yaml


def test_optimize_start_and_replan_continue_a_saved_result(tmp_path):
    scenario = tmp_path / "small.yaml"
    scenario.write_text(small_carm_yaml())
    first, second, third = tmp_path / "first", tmp_path / "second", tmp_path / "third"
    done = run(
        "optimize",
        scenario,
        "--method",
        "minimax",
        "--max-evaluations",
        "150",
        "--out",
        first,
        "--quiet",
    )
    assert done.returncode == 0, done.stderr
    saved = json.loads((first / "summary.json").read_text())
    done = run(
        "optimize",
        scenario,
        "--method",
        "minimax",
        "--start",
        first,
        "--max-evaluations",
        "100",
        "--out",
        second,
        "--quiet",
    )
    assert done.returncode == 0, done.stderr
    again = json.loads((second / "summary.json").read_text())
    assert again["initial_cost"] == saved["cost"] and again["cost"] <= saved["cost"]
    longer = tmp_path / "longer.yaml"
    longer.write_text(small_carm_yaml(duration=4.4))
    done = run("replan", longer, "--from", first, "--time-budget", "20", "--out", third)
    assert done.returncode == 0, done.stderr
    assert "replanned from" in done.stdout
    replanned = json.loads((third / "summary.json").read_text())
    assert replanned["duration_s"] == 4.4 and replanned["cost"] <= replanned["initial_cost"]
    # The replanned path keeps the first one's parameters where they fit (same volumes).
    u1 = [v["u"] for v in json.loads((first / "parameters.json").read_text())["volumes"]]
    u3 = [v["u"] for v in json.loads((third / "parameters.json").read_text())["volumes"]]
    assert len(u1) == len(u3) and np.all(np.isfinite(np.concatenate(u3)))


def test_global_flags_need_the_global_method(tmp_path):
    scenario = tmp_path / "small.yaml"
    scenario.write_text(small_carm_yaml())
    done = run(
        "optimize",
        scenario,
        "--method",
        "minimax",
        "--strategy",
        "branches",
        "--out",
        tmp_path / "out",
    )
    assert done.returncode != 0
    assert "--strategy, --seed: options of the global method" in done.stderr
    done = run("optimize", scenario, "--method", "global", "--strategy", "hops")
    assert done.returncode == 2 and "invalid choice: 'hops'" in done.stderr
