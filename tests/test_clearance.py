"""Collision clearance, checked independently: a sphere on a one-joint arm against a
sphere obstacle in closed form; a path through an obstacle reported with the right
pair and time; the final check against a scene-graph query of the saved
trajectory.csv written here; bad obstacle input; and no change without obstacles."""

import csv
import json
import math

import numpy as np
import pytest
from small_case import POINTER_ARM, POINTER_TIP, POINTER_URDF

import drakerelax as dr
from drakerelax.check.clearance import ClearanceCheck, SphereModel, scene_graph_clearance
from drakerelax.robot.obstacles import SphereSpec, obstacle
from drakerelax.scenario.schema import ClearanceSpec

#: A one-joint arm: a sphere of radius TIP_R at distance ARM from the joint axis (z).
ARM, TIP_R, ONE_JOINT = POINTER_ARM, POINTER_TIP, POINTER_URDF
#: The obstacle: a sphere of radius BALL_R centred at BALL.
BALL, BALL_R = np.array([0.0, 1.0, 0.0]), 0.15


@pytest.fixture(scope="module")
def pointer(tmp_path_factory):
    path = tmp_path_factory.mktemp("pointer") / "pointer.urdf"
    path.write_text(ONE_JOINT)
    ball = obstacle("sphere", SphereSpec(name="ball", position=list(BALL), radius=BALL_R), "e")
    return dr.Robot(path, "tool", base_frame="base", obstacles=[ball])


def closed_form(q):
    """Distance between the tip sphere at angle q and the ball."""
    tip = ARM * np.stack([np.cos(q), np.sin(q), np.zeros_like(q)], axis=-1)
    return np.linalg.norm(tip - BALL, axis=-1) - TIP_R - BALL_R


def test_sphere_against_sphere_in_closed_form(pointer):
    q = np.linspace(-3, 3, 301)
    model = SphereModel(pointer, 0.05)
    distance, names = model.sample_distances(q[:, None])
    np.testing.assert_allclose(distance, closed_form(q), atol=1e-12)
    assert set(names) == {("tip", "ball")}
    drake, pairs, _ = scene_graph_clearance(pointer, q[:, None], q, 0.05, horizon=5.0)
    np.testing.assert_allclose(drake, closed_form(q), atol=1e-9)


def test_interval_bound_holds_between_samples(pointer):
    """The search's bound on a coarse subsample is below the true clearance everywhere
    in each interval (dense closed form), and equals the numpy reference."""
    t = np.linspace(0.0, 2.0, 21)
    q = 1.2 * np.sin(1.3 * t) + 0.4  # passes near the ball (at +90°)
    model = SphereModel(pointer, 0.05)
    bound = model.interval_bounds(q[:, None], threshold=np.inf) + model.min_distance
    compiled = model.interval_bounds_compiled(q[:, None], threshold=np.inf) + 0.05
    np.testing.assert_allclose(compiled, bound, atol=1e-12)
    dense_t = np.linspace(0.0, 2.0, 20001)
    dense = closed_form(1.2 * np.sin(1.3 * dense_t) + 0.4)
    interval = np.minimum(np.searchsorted(t, dense_t, side="right") - 1, len(bound) - 1)
    assert np.all(dense >= bound[interval] - 1e-12)
    assert np.max(dense[interval == np.argmin(bound)]) > bound.min()  # not vacuous


def test_path_through_an_obstacle_names_the_pair_and_time(pointer):
    """The arm sweeps through the ball: the final check finds the pair, and the closest
    sample is within one sample period of the closed-form closest time."""
    law = dr.MinimumJerk(2.0)
    via = np.array([[0.0], [0.8], [1.6]])
    trajectory = dr.build_trajectory(pointer, via, law, 250.0)
    check = ClearanceCheck(pointer, ClearanceSpec(min_distance=0.05), 250.0)
    clearance, violations = check.final_check(trajectory, 250.0)
    dense_t = np.linspace(0.0, 2.0, 200001)
    dense = closed_form(trajectory.positions(dense_t)[:, 0])
    assert clearance.pair == ("tip", "ball")
    assert abs(clearance.time_s - dense_t[np.argmin(dense)]) <= 1 / 250
    assert clearance.min_clearance_m == pytest.approx(dense.min(), abs=1e-6)
    (violation,) = violations
    assert violation.kind == "collision" and violation.pair == ("tip", "ball")
    assert violation.value < 0 < violation.limit == 0.05


def test_final_bound_between_samples_is_taken_on_the_uniform_grid(pointer):
    """Via-point times between samples join the distance check, not the bound: its
    chord deviation comes from second differences, which a grid with a short interval
    next to a full one would inflate (it lowered the patient case below its margin)."""
    law = dr.MinimumJerk(2.0)
    trajectory = dr.build_trajectory(pointer, np.array([[-1.2], [-0.9], [-0.5]]), law, 250.0)
    check = ClearanceCheck(pointer, ClearanceSpec(min_distance=0.05), 250.0)
    grid = np.arange(501) / 250.0
    off_grid = [0.6011, 1.3007]  # 0.1 ms and 0.7 ms past a sample
    clearance, _ = check.final_check(trajectory, 250.0, off_grid)
    uniform = check.model.interval_bounds(trajectory.positions(grid), threshold=np.inf)
    assert clearance.bound == pytest.approx(uniform.min() + 0.05, abs=1e-12)
    dense_t = np.linspace(0.0, 2.0, 200001)
    assert closed_form(trajectory.positions(dense_t)[:, 0]).min() >= clearance.bound - 1e-12
    assert set(off_grid) <= set(clearance.t.tolist())  # the distances do include them


def _drake_min_clearance(robot, q):
    """An independent scene-graph query: min signed distance over robot-obstacle pairs."""
    plant, scene_graph = robot.plant, robot.scene_graph
    context = robot.diagram.CreateDefaultContext()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), q)
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    inspector = query.inspector()
    best = math.inf
    for pair in query.ComputeSignedDistancePairwiseClosestPoints(2.0):
        names = [inspector.GetName(pair.id_A), inspector.GetName(pair.id_B)]
        obstacle_side = [n.startswith("obstacle::") for n in names]
        if sum(obstacle_side) == 1:
            best = min(best, pair.distance)
    return best


def test_final_check_agrees_with_an_independent_query_of_the_saved_csv(tmp_path):
    scenario = dr.load_scenario(dr.bundled_scenario("carm_patient"))
    scenario.clearance = ClearanceSpec(min_distance=0.05, self_collision=False)
    result = dr.optimize(scenario, "rubber_band", iterations=0)
    result.save(tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    with open(tmp_path / "trajectory.csv") as stream:
        rows = [[float(v) for v in row] for row in list(csv.reader(stream))[1:]]
    rows = np.array(rows)
    distances = np.array([_drake_min_clearance(scenario.robot, row[1:]) for row in rows[::5]])
    k = int(np.argmin(distances))
    # The final check ran on every sample (and the via-points); the query here on every
    # fifth: it cannot be below, and its minimum is within the motion of 5 samples.
    assert summary["min_clearance_m"] <= distances.min() + 1e-9
    assert summary["min_clearance_m"] >= distances.min() - 0.02
    assert abs(summary["clearance_time_s"] - rows[::5][k, 0]) <= 5 / 250 + 0.05
    assert summary["clearance_pair"][1] in ("table", "patient")
    assert "initial_clearance" in summary
    assert summary["feasible"] == (summary["clearance_bound_m"] >= 0.05 and result.feasible)
    # the user-facing checker re-derives the same clearance from the saved files
    from drakerelax.testing import check_result

    report = check_result(scenario, tmp_path)
    assert summary["min_clearance_m"] - 1e-9 <= report.clearance.min_distance_m
    assert report.clearance.min_distance_m <= summary["min_clearance_m"] + 0.002
    with pytest.raises(AssertionError, match="clearance"):
        report.assert_clearance()


def test_scenario_without_environment_is_unchanged(case_a):
    assert case_a.clearance is None and case_a.robot.obstacles == ()
    evaluator = dr.Evaluator.of(case_a)
    assert evaluator.clearance is None
    assert evaluator.initial().clearance is None


@pytest.mark.parametrize(
    "entry, message",
    [
        (
            "- box: {name: t, position: [1, 0, 0], size: [1, -1, 1]}",
            r"environment\[0\]\.box\.size: must be positive",
        ),
        ("- cone: {name: t, position: [1, 0, 0]}", r"environment\[0\]\.cone: unknown key"),
        (
            "- sphere: {name: a, position: [1, 0, 0], radius: 0.1}\n"
            "  - sphere: {name: a, position: [2, 0, 0], radius: 0.1}",
            r"environment\[1\]\.name: duplicate obstacle name 'a'",
        ),
        (
            "- sphere: {position: [1, 0, 0], radius: 0.1}",
            r"environment\[0\]\.sphere\.name: missing",
        ),
    ],
)
def test_bad_obstacles_are_one_line_errors(entry, message):
    from small_case import small_carm_yaml

    text = small_carm_yaml() + f"environment:\n  {entry}\n"
    with pytest.raises(dr.DrakeRelaxError, match=message) as error:
        dr.scenario_from_yaml(text)
    assert "\n" not in str(error.value)
