"""Warm starts, replans, the saved law and the one history: each re-derived from the
saved files (trajectory.csv, parameters.json, summary.json) or by forward kinematics."""

import json

import numpy as np
import pytest
from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.scenario import scenario_from_yaml
from drakerelax.search.core import Run


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    scenario = scenario_from_yaml(small_carm_yaml(), ".")
    result = dr.optimize(scenario, "minimax", max_evaluations=300)
    out = tmp_path_factory.mktemp("saved")
    result.save(out)
    return scenario, result, out


def csv_q(folder):
    return np.loadtxt(folder / "trajectory.csv", delimiter=",", skiprows=1)[:, 1:]


def test_a_saved_result_continues_where_it_stopped(saved):
    scenario, result, out = saved
    assert (out / "parameters.json").is_file()
    warm = dr.optimize(scenario, "minimax", start=out, max_evaluations=200)
    # The warm start rebuilds the saved path: its trajectory is the CSV's.
    q0 = warm.initial_trajectory.sample(scenario.sample_rate_hz).q
    np.testing.assert_allclose(q0, csv_q(out), atol=1e-9)
    assert warm.initial_cost == pytest.approx(
        json.loads((out / "summary.json").read_text())["cost"]
    )
    assert warm.cost <= warm.initial_cost
    assert any("warm start" in note for note in warm.notes)


def test_a_changed_scenario_gets_the_parameters_projected_into_its_volumes(saved):
    _, result, out = saved
    tight = small_carm_yaml().replace("angle_tolerance_deg: 6", "angle_tolerance_deg: 1.5")
    changed = scenario_from_yaml(tight, ".")
    warm = dr.replan(changed, out, time_budget_s=None, max_evaluations=100)
    # By FK, each via-point of the projected start lies in its changed (smaller) volume.
    for volume, point in zip(changed.volumes, warm.initial_via_points):
        assert volume.contains(changed.robot.tool_pose(point.q))
    saved_u = [
        np.array(v["u"]) for v in json.loads((out / "parameters.json").read_text())["volumes"]
    ]
    assert any(np.max(np.abs(u[1:3])) > np.radians(1.5) for u in saved_u)  # some were clipped
    assert warm.feasible and warm.cost <= warm.initial_cost


def test_a_start_of_another_shape_is_a_one_line_error(saved):
    _, _, out = saved
    fewer = small_carm_yaml().replace("stop_deg: 30", "stop_deg: 20")
    with pytest.raises(dr.ScenarioError, match=r"start: .* 7 via-volumes, the scenario 6"):
        dr.optimize(scenario_from_yaml(fewer, "."), "minimax", start=out)
    scenario = scenario_from_yaml(small_carm_yaml(), ".")
    with pytest.raises(dr.DrakeRelaxError, match=r"start: .*nothing: no such result folder"):
        dr.optimize(scenario, "minimax", start=out / "nothing")
    with pytest.raises(dr.DrakeRelaxError, match=r"start: .*parameters.json not found"):
        dr.optimize(scenario, "minimax", start=out.parent)


def test_a_replan_under_a_budget_keeps_it(saved):
    """The budget ends the run (not the evaluations): the stop reason says so."""
    _, result, out = saved
    longer = scenario_from_yaml(small_carm_yaml(duration=4.4), ".")
    replanned = dr.replan(longer, result, time_budget_s=0.05, max_evaluations=100_000)
    assert replanned.stopped_by is dr.StopReason.TIME_BUDGET
    assert replanned.cost <= replanned.initial_cost


def test_a_jointly_optimised_law_is_the_one_summary_reports(tmp_path):
    """The tool point's arc length along trajectory.csv (FK), normalised, is the law
    rebuilt from summary.json's motion_law_nodes."""
    text = small_carm_yaml().replace(
        "optimizer: {iterations: 2, initial_step: 0.25}",
        "optimizer: {method: minimax, minimax: {max_evaluations: 300}, "
        "motion_law: {nodes: 9, jointly: true}}",
    )
    scenario = scenario_from_yaml(text, ".")
    dr.optimize(scenario).save(tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    data = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1)
    p = np.array([scenario.robot.tool_pose(q).translation() for q in data[:, 1:]])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    law = dr.Nodes(summary["duration_s"], summary["motion_law_nodes"])
    assert len(summary["motion_law_nodes"]) == 9
    assert np.max(np.abs(arc / arc[-1] - law.evaluate(data[:, 0])[0])) <= 2e-3
    # parameters.json keeps the same law, for a warm start.
    saved = json.loads((tmp_path / "parameters.json").read_text())["motion_law"]
    np.testing.assert_array_equal(saved["values"], summary["motion_law_nodes"])


class _Path:
    """What Run reads of an evaluation: a cost and its violations."""

    def __init__(self, cost, violation=None):
        self.cost = cost
        violations = [] if violation is None else [violation]
        self.feasibility = dr.Feasibility(violations)
        self.clearance = None


def test_an_infeasible_start_is_restored_apart_and_history_never_rises():
    over = dr.Violation("velocity", "j1", 1.0, 3.0, 2.0)  # 50 % beyond its limit
    run = Run(_Path(1.0, over), require_feasible=False)
    run.offer(_Path(0.8, dr.Violation("velocity", "j1", 1.0, 2.5, 2.0)))
    run.end_iteration()
    run.offer(_Path(1.5))  # the first feasible path: taken, though dearer
    run.end_iteration()
    run.offer(_Path(0.9, over))  # cheaper but infeasible: never replaces a feasible best
    run.offer(_Path(1.2))
    run.end_iteration()
    assert [e["violation"] for e in run.restoration_history] == pytest.approx([0.5, 0.25])
    assert run.history == [1.5, 1.2] and run.best.cost == 1.2
    assert run.iterations == 3


def test_the_patient_case_history_is_the_best_feasible_cost():
    scenario = dr.load_scenario("carm_patient")
    result = dr.optimize(scenario, "minimax", max_evaluations=600)
    assert result.restoration_history  # the nominal path breaks the clearance margin
    assert result.restoration_history[0]["violation"] > 0
    if result.history:
        assert np.all(np.diff(result.history) <= 0)
        assert result.history[-1] == result.cost and result.feasible
        # Feasible by the final check: Drake's clearance on every sample.
        assert float(np.min(result.clearance.distance)) >= result.clearance.min_distance - 1e-6


def test_a_moved_isocenter_keeps_the_saved_tool_positions(saved):
    """After the isocenter moves 5 mm, the start that keeps the poses puts each via-point
    near where the saved configuration had the tool (FK; the approach axis must now
    point at the moved apex, so not exactly), inside the moved volume; the clipped start
    moves the tool by the 5 mm."""
    from drakerelax.search.warm_start import poses_kept, projected, start_point

    _, result, out = saved
    moved = scenario_from_yaml(
        small_carm_yaml().replace("isocenter: [1.7, 0.0, 1.0]", "isocenter: [1.7, 0.005, 1.0]"),
        ".",
    )
    point = start_point(out)
    clipped = projected(point, moved.volumes)
    u = poses_kept(point, moved.volumes, moved.robot, clipped)
    assert u is not None
    kept, moved_by = [], []
    for volume, u_i, c_i, q_i in zip(moved.volumes, u, clipped, point.q):
        X = volume.pose(u_i)
        p_saved = moved.robot.tool_pose(q_i).translation()
        kept.append(np.linalg.norm(X.translation() - p_saved))
        moved_by.append(np.linalg.norm(volume.pose(c_i).translation() - p_saved))
        assert kept[-1] <= moved_by[-1] + 1e-9  # never farther than the clipped start
        assert volume.contains(X)
    # Where the bounds allow it (most via-points), the tool stays within 0.2 mm.
    assert np.median(kept) < 2e-4 and min(moved_by) > 4e-3
    warm = dr.optimize(moved, "minimax", start=out, max_evaluations=1)
    assert any("poses kept" in note or "clipped" in note for note in warm.notes)


def test_a_halved_tolerance_scales_the_saved_deviations(saved):
    from drakerelax.search.warm_start import scaled, start_point

    _, result, out = saved
    tight = small_carm_yaml().replace("angle_tolerance_deg: 6", "angle_tolerance_deg: 3")
    changed = scenario_from_yaml(tight, ".")
    point = start_point(out)
    u = scaled(point, changed.volumes)
    for u_new, u_old in zip(u, point.u):
        np.testing.assert_allclose(u_new[0], u_old[0])  # the distance tolerance is the same
        np.testing.assert_allclose(u_new[1:3], 0.5 * u_old[1:3], rtol=1e-12)
