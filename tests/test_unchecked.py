"""Honest limits: a bound that no joint has (acceleration: no URDF carries it) is said
everywhere a result is read, and is an error when required.

The model's lack of acceleration limits is re-derived from Drake's own parse of the URDF;
the result is then checked in every place it is read: summary.json, the notes, the
report, ``check_result`` / ``assert_feasible`` and the command line.
"""

import json
import math

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.cli import main
from drakerelax.errors import ScenarioError
from drakerelax.robot import models_dir
from drakerelax.testing import UncheckedBoundWarning, assert_feasible, check_result

#: The small C-arm case without the scenario's acceleration limits.
NO_ACCELERATION = "\n".join(
    line for line in small_carm_yaml().splitlines() if "acceleration_limits" not in line
)


def test_the_bundled_models_carry_no_acceleration_limits():
    """Drake's parse of each URDF, not the robot's: every acceleration bound infinite."""
    for name in ("carm_robot.urdf", "ur5e.urdf"):
        plant = MultibodyPlant(0.0)
        Parser(plant).AddModels(str(models_dir() / "robots" / name))
        plant.Finalize()
        assert np.all(np.isinf(plant.GetAccelerationUpperLimits())), name


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    scenario = dr.scenario_from_yaml(NO_ACCELERATION)
    out = tmp_path_factory.mktemp("unchecked")
    result = dr.optimize(scenario, "rubber_band", iterations=1)
    result.save(out)
    return scenario, result, out


def test_the_result_says_acceleration_is_unchecked(saved):
    scenario, result, out = saved
    assert scenario.unchecked == ["acceleration"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["unchecked"] == ["acceleration"]
    assert any(n.startswith("acceleration: not checked") for n in summary["notes"])
    # feasible covers what was checked: positions and velocities, re-derived here.
    report = check_result(scenario, out)
    assert report.unchecked == ["acceleration"]
    assert any("acceleration: not checked" in n for n in report.notes)
    assert "acceleration: not checked" in str(report)
    velocity = np.abs(np.diff(report.q, axis=0)) * summary["sample_rate_hz"]
    assert np.all(velocity <= scenario.robot.velocity_limits * (1 + 1e-3))


def test_assert_feasible_warns_and_fails_when_required(saved):
    scenario, _, out = saved
    with pytest.warns(UncheckedBoundWarning, match="acceleration: not checked"):
        assert_feasible(scenario, out)
    with pytest.raises(AssertionError, match="acceleration: not checked.*required"):
        assert_feasible(scenario, out, require=["acceleration"])


def test_the_report_says_so(saved, tmp_path):
    _, result, _ = saved
    page = dr.write_report(result, tmp_path / "report.html").read_text()
    assert "not checked" in page and "acceleration" in page


def test_a_scenario_with_limits_checks_everything():
    scenario = dr.scenario_from_yaml(small_carm_yaml())
    assert scenario.unchecked == []
    assert np.all(np.isfinite(scenario.robot.acceleration_limits))


def test_require_in_the_scenario_is_an_error():
    text = NO_ACCELERATION + "\nfeasibility: {require: [acceleration]}\n"
    with pytest.raises(ScenarioError, match=r"^feasibility\.require: acceleration is required"):
        dr.scenario_from_yaml(text)
    with pytest.raises(ScenarioError, match="unknown bound 'jerk'"):
        dr.scenario_from_yaml(small_carm_yaml() + "\nfeasibility: {require: [jerk]}\n")
    # Given in the scenario, the bound is there: no error.
    dr.scenario_from_yaml(small_carm_yaml() + "\nfeasibility: {require: [acceleration]}\n")


def test_command_line_says_so_and_strict_refuses(saved, tmp_path, capsys):
    scenario, _, out = saved
    path = tmp_path / "small.yaml"
    path.write_text(NO_ACCELERATION)
    assert main(["optimize", str(path), "--strict", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--strict: acceleration is required" in err
    assert not (tmp_path / "o" / "summary.json").exists()
    assert main(["check", str(path), str(out)]) == 0
    assert "note: acceleration: not checked" in capsys.readouterr().out
    assert main(["check", str(path), str(out), "--strict"]) == 1
    assert "required" in capsys.readouterr().out
    code = main(["optimize", str(path), "--iterations", "0", "--out", str(tmp_path / "o2")])
    assert code == 0
    err = capsys.readouterr().err
    assert "small_carm: acceleration: not checked" in err
    assert math.isfinite(json.loads((tmp_path / "o2" / "summary.json").read_text())["cost"])
