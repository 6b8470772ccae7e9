"""What a new user meets first (issue 23): help for every option, a `check` that says
what it verified, no lock file left behind, a readable Scenario, scipy-shaped answers
for a scalar time, and an unknown scenario name answered with the bundled ones."""

import argparse
import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest
from small_case import run_cli, small_carm_yaml

import drakerelax as dr
from drakerelax.cli.parser import build_parser
from drakerelax.io.files import LOCK, output_lock
from drakerelax.testing import check_result


def _subparsers(parser):
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return sub.choices


def test_every_option_of_every_subcommand_has_help():
    parser = build_parser()
    missing = [
        f"{name} {'/'.join(action.option_strings) or action.dest}"
        for name, command in [("drakerelax", parser), *_subparsers(parser).items()]
        for action in command._actions
        if not isinstance(action, argparse._SubParsersAction)
        and not (action.help and action.help.strip())
    ]
    assert missing == []


def test_iterations_help_says_what_each_method_does():
    help_text = _subparsers(build_parser())["optimize"].format_help()
    flat = " ".join(help_text.split())
    for method_says in ("rubber_band: sweeps", "minimax: SLP steps at most", "global: not taken"):
        assert method_says in flat


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    folder = tmp_path_factory.mktemp("user")
    scenario = dr.scenario_from_yaml(small_carm_yaml())
    result = dr.optimize(scenario, iterations=1)
    result.save(folder / "out")
    (folder / "small.yaml").write_text(small_carm_yaml())
    return folder, scenario, result


def test_no_lock_file_is_left_by_save_or_by_the_command(saved, tmp_path):
    folder = saved[0]
    assert not (folder / "out" / LOCK).exists()
    done = run_cli("optimize", folder / "small.yaml", "--method", "rubber_band",
                   "--iterations", "0", "--out", tmp_path / "cli", "--quiet")  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "cli" / "summary.json").is_file() and not (tmp_path / "cli" / LOCK).exists()


def test_the_lock_still_excludes_a_second_writer_while_held(tmp_path):
    with output_lock(tmp_path / "o"):
        assert (tmp_path / "o" / LOCK).is_file()
        probe = run_cli("optimize", "nothing.yaml", "--out", tmp_path / "o")
        assert probe.returncode == 2 and "another drakerelax run" in probe.stderr
    assert not (tmp_path / "o").exists()  # nothing was written: no folder either


def test_check_lists_what_it_verified(saved):
    folder, scenario, _ = saved
    out = folder / "out"
    report = check_result(scenario, out)
    rows = list(csv.reader(open(out / "trajectory.csv")))[1:]
    points = json.loads((out / "via_points.json").read_text())
    text = str(report)
    assert f"checked: membership: {len(points)} of {len(points)} via-points inside" in text
    assert f"checked: limits: position, velocity, acceleration on {len(rows)} rows" in text
    assert "checked: cost: max_joint_jerk" in text
    summary = json.loads((out / "summary.json").read_text())
    found = re.search(r"checked: envelope: shortest traversal ([\d.]+) s by toppra", text)
    assert found and float(found.group(1)) == pytest.approx(summary["min_duration_s"], rel=0.02)
    done = run_cli("check", folder / "small.yaml", out)
    assert done.returncode == 0 and "checked: membership" in done.stdout, done.stderr


def test_scenario_repr_says_what_it_holds(saved):
    scenario = saved[1]
    text = repr(scenario)
    from pydrake.common.yaml import yaml_load

    spec = yaml_load(data=small_carm_yaml())
    assert text.startswith(f"Scenario(name={spec['name']!r}, robot='carm_robot.urdf'")
    assert f"{len(scenario.volumes)} via-volumes" in text and "truncated_cone" in text
    assert "cost='max_joint_jerk' at 250 Hz" in text and "\n" not in text


def test_evaluate_answers_a_scalar_time_as_scipy_does(saved):
    trajectory = saved[2].trajectory
    nq = len(trajectory.joint_names)
    at_one = trajectory.evaluate(1.0)
    at_many = trajectory.evaluate([0.5, 1.0])
    for scalar, array in zip(at_one, at_many, strict=True):
        assert scalar.shape == (nq,) and array.shape == (2, nq)
        np.testing.assert_array_equal(scalar, array[1])
    np.testing.assert_allclose(at_one[0], trajectory.positions(np.array([1.0]))[0], atol=1e-12)
    assert trajectory.evaluate(np.float64(1.0))[0].shape == (nq,)
    assert trajectory.evaluate(np.array([1.0]))[0].shape == (1, nq)


def test_an_unknown_scenario_name_lists_the_bundled_ones():
    bundled = sorted(p.stem for p in (Path(dr.robot.models_dir()) / "scenarios").glob("*.yaml"))
    with pytest.raises(dr.DrakeRelaxError) as info:
        dr.load_scenario("no_such_thing")
    message = str(info.value)
    assert message.startswith("'no_such_thing': no such file, and no bundled scenario")
    assert f"(bundled: {', '.join(bundled)})" in message
