"""Never worse, really (issue 23), on a gluing task of our own: a bead of glue along a
line low in front of the bundled UR5e, tool pointing down, self-collision on, no
``q_seed``. The cheapest IK branch at via-point 0 (what the loader took before) folds
the forearm into the shoulder; the loader now takes a branch whose nominal path keeps
the clearance. With the colliding branch forced, the collision is said before the
search (pair and distance, by Drake's own query here), and the run returns the start
unless the costlier path it found is feasible: with a self margin of 0 the search's best
costs 30x the start and still collides (the start is returned), with 5 mm it frees the
start at a lower cost. One margin per pair (obstacles 30 mm, the robot against itself
0 or 5 mm): optimize, summary.json, check, drakerelax.testing and the report all give
the self pair its own."""

import dataclasses
import json
import logging

import numpy as np
import pytest
from small_case import run_cli

import drakerelax as dr
from drakerelax.scenario.seed import choose_branch, seed_branches
from drakerelax.testing import check_result

OBSTACLE_MARGIN, SELF_MARGIN = 0.03, 0.005


def glue_yaml(q_seed=None, self_margin=SELF_MARGIN):
    """Six pose balls along y at x = 0.2 m, z = 0.2 m, the tool's z axis down."""
    balls = "\n".join(
        f"  - pose_ball: {{position: [0.2, {0.06 * k:.2f}, 0.2], rpy_deg: [180, 0, 0], "
        "radius: 0.002, axis_tolerance_deg: 10, roll_tolerance_deg: 180}"
        for k in range(6)
    )
    seed = f"\n        q_seed: {[float(v) for v in q_seed]}," if q_seed is not None else ""
    return f"""
name: glue_bead
robot: {{model: package://drakerelax/robots/ur5e.urdf, tool_frame: tool0,{seed}
        acceleration_limits: [10, 10, 10, 10, 10, 10]}}
path:
{balls}
motion_law: {{minimum_jerk: {{duration: 4.0}}}}
clearance: {{self_collision: true, min_distance: {OBSTACLE_MARGIN},
            self_min_distance: {self_margin}}}
sample_rate_hz: 250
"""


def drake_self_distances(robot, Q):
    """Per configuration, the smallest signed distance between two unfiltered robot
    geometries: Drake's query, independent of drakerelax's clearance code."""
    plant, scene_graph = robot.plant, robot.scene_graph
    context = robot.diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    sg_context = scene_graph.GetMyContextFromRoot(context)
    out = []
    for q in Q:
        plant.SetPositions(plant_context, q)
        query = scene_graph.get_query_output_port().Eval(sg_context)
        inspector = query.inspector()
        pairs = query.ComputeSignedDistancePairwiseClosestPoints(1.0)
        best = (np.inf, ("", ""))
        for p in pairs:
            names = (inspector.GetName(p.id_A), inspector.GetName(p.id_B))
            if p.distance < best[0]:
                best = (p.distance, tuple(n.split("::")[-1] for n in names))
        out.append(best)
    return out


@pytest.fixture(scope="module")
def glue():
    return dr.scenario_from_yaml(glue_yaml())


@pytest.fixture(scope="module")
def old_choice(glue):
    """The branch the loader took before: the cheapest, clearance not looked at."""
    robot = glue.robot
    branches = seed_branches(robot, glue.volumes, glue.motion_law, glue.cost, glue.sample_rate_hz)
    return choose_branch(branches, robot.position_lower, robot.position_upper)


def _nominal_distances(scenario, rate=50.0):
    from drakerelax.evaluation.evaluator import Evaluator

    trajectory = Evaluator.of(scenario).initial().trajectory
    t = np.arange(0.0, trajectory.duration + 1e-9, 1.0 / rate)
    return t, drake_self_distances(scenario.robot, trajectory.positions(t))


def test_the_old_choice_collides_and_the_loader_now_takes_a_clear_branch(glue, old_choice):
    forced = dr.scenario_from_yaml(glue_yaml(old_choice.q0))
    _, old = _nominal_distances(forced)
    assert min(d for d, _ in old) < 0.0  # the reproduction: the cheapest branch collides
    assert not np.allclose(glue.q_seed, old_choice.q0)
    _, new = _nominal_distances(glue)
    assert min(d for d, _ in new) >= SELF_MARGIN - 1e-5
    assert glue.seed_choice.clear is True and glue.seed_choice.cost >= old_choice.cost


@pytest.fixture(scope="module", params=[0.0, SELF_MARGIN], ids=["self-0mm", "self-5mm"])
def forced_run(request, old_choice, tmp_path_factory):
    """The colliding branch as q_seed: the warning, the result and its saved files."""
    scenario = dr.scenario_from_yaml(glue_yaml(old_choice.q0, request.param))
    records = []
    handler = logging.Handler()
    handler.emit = records.append
    logger = logging.getLogger("drakerelax")
    logger.addHandler(handler)
    try:
        progress = []
        result = dr.optimize(scenario, progress=lambda i, c: progress.append((len(records), i)))
    finally:
        logger.removeHandler(handler)
    out = tmp_path_factory.mktemp("glue")
    result.save(out)
    return scenario, result, records, progress, out, request.param


def test_a_colliding_start_is_said_before_the_search(forced_run):
    scenario, result, records, progress, _, margin = forced_run
    warnings = [r.getMessage() for r in records if r.levelno >= logging.WARNING]
    assert warnings and warnings[0].startswith("the start collides: ")
    assert all(seen >= 1 for seen, _ in progress)  # said before the first iteration ended
    # The pair and the distance, against Drake's own query on the start at that time.
    t0 = float(warnings[0].rsplit("t = ", 1)[1].split(" ")[0])
    ((distance, pair),) = drake_self_distances(
        scenario.robot, result.initial_trajectory.positions(np.array([t0]))
    )
    assert f"{pair[0]} – {pair[1]}" in warnings[0] or f"{pair[1]} – {pair[0]}" in warnings[0]
    assert f"at {1e3 * distance:.2f} mm" in warnings[0]
    assert f"margin {1e3 * margin:.0f} mm (the robot against itself)" in warnings[0]
    assert distance < 0.0


def test_never_worse_than_the_start(forced_run):
    scenario, result, *_, margin = forced_run
    start = result.initial_trajectory
    t = np.arange(0.0, start.duration + 1e-9, 0.02)
    start_distance = min(d for d, _ in drake_self_distances(scenario.robot, start.positions(t)))
    start_ok = start_distance >= margin - 1e-5 and result.initial_feasibility.ok
    if result.cost > result.initial_cost:
        # Only a feasible path beats an infeasible start, and the notes give both figures.
        assert result.feasible and not start_ok
        final = result.trajectory.positions(t)
        assert min(d for d, _ in drake_self_distances(scenario.robot, final)) >= margin - 1e-5
        assert any("kept a path costlier" in n and f"{result.cost:.6g}" in n for n in result.notes)
    else:
        assert result.cost <= result.initial_cost
    if margin == 0.0 and not result.feasible:  # the best costs more and still collides
        assert not result.feasible and result.cost == result.initial_cost
        note = next(n for n in result.notes if n.startswith("returned the start"))
        assert f"{result.initial_cost:.6g} → " in note and "not feasible" in note
        np.testing.assert_array_equal(result.trajectory.positions(t), start.positions(t))
        assert result.history[-1] == result.cost


def test_one_margin_per_pair_everywhere(forced_run, tmp_path):
    scenario, result, _, _, out, margin = forced_run
    c = result.clearance
    assert c.is_self_pair and c.margin == margin  # optimize
    collisions = [v for v in result.feasibility.violations if v.kind == "collision"]
    assert {v.limit for v in collisions} <= {margin}
    assert bool(collisions) == (not result.feasible)
    summary = json.loads((out / "summary.json").read_text())  # summary.json
    assert summary["min_distance_m"] == margin
    assert summary["clearance_margins_m"] == {"obstacles": OBSTACLE_MARGIN, "self": margin}
    report = check_result(scenario, out)  # drakerelax.testing
    assert report.clearance.required_m == margin
    findings = [f for f in report.findings if f.kind == "collision"]
    assert bool(findings) == (not result.feasible)
    for finding in findings:
        assert finding.limit == margin and f"below limit {margin:g} m" in finding.message
    scenario_file = tmp_path / "glue.yaml"
    scenario_file.write_text(glue_yaml(scenario.q_seed, margin))
    cli = run_cli("check", scenario_file, out)  # drakerelax check
    assert cli.returncode == (0 if result.feasible else 1), cli.stderr
    assert f"margin {1e3 * margin:.0f} mm (the robot against itself)" in cli.stdout
    assert "30 mm" not in cli.stdout and "0.03 m" not in cli.stdout
    page = dr.write_report(result, tmp_path / "report.html", scenario).read_text()  # report
    assert f"margin {1e3 * margin:.0f} mm (the robot against itself)" in page


def test_old_choice_is_what_the_old_rule_gives(glue, old_choice):
    """The fixture's 'old choice' is the cheapest branch with the clearance ignored."""
    branches = seed_branches(
        glue.robot, glue.volumes, glue.motion_law, glue.cost, glue.sample_rate_hz, glue.clearance
    )
    ignored = [dataclasses.replace(b, clear=None) for b in branches]
    assert choose_branch(ignored, glue.robot.position_lower, glue.robot.position_upper).index == (
        old_choice.index
    )
