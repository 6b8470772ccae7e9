"""The minimax SLP and the global layer, checked independently: a two-parameter problem
whose minimax optimum a dense grid finds, the max jerk by third differences of sampled
positions, membership by forward kinematics, the law kept a valid motion law when it is
optimised jointly, and reproducible seeded global runs."""

import concurrent.futures

import numpy as np
import pytest
from small_case import small_carm_yaml, third_difference_jerk

import drakerelax as dr
from drakerelax.scenario import MinimaxSettings
from drakerelax.search.global_search import random_starts
from drakerelax.search.minimax import minimax
from drakerelax.volumes import ViaVolume

#: The two free coordinates of the restricted problem: (volume, coordinate) = the first
#: tilt of cones 0 and 1.
FREE = [(0, 1), (1, 1)]


class Restricted(ViaVolume):
    """A volume with only some coordinates free (the others fixed at 0)."""

    kind = "restricted"

    def __init__(self, volume, free):
        self.volume = volume
        self.parameter_names = volume.parameter_names
        mask = np.zeros(volume.num_parameters, bool)
        mask[list(free)] = True
        self.lower = np.where(mask, volume.lower, 0.0)
        self.upper = np.where(mask, volume.upper, 0.0)

    def project(self, u):
        return self.volume.project(np.clip(np.asarray(u, float), self.lower, self.upper))

    def pose(self, u):
        return self.volume.pose(u)

    def why_outside(self, X_WG, tol_m=1e-5, tol_rad=1e-4):
        return self.volume.why_outside(X_WG, tol_m, tol_rad)

    def add_constraints(self, ik, frame_G, frame_W):
        self.volume.add_constraints(ik, frame_G, frame_W)


def evaluator_of(scenario, volumes=None):
    return dr.Evaluator(
        scenario.robot,
        volumes or scenario.volumes,
        scenario.motion_law,
        scenario.cost,
        scenario.sample_rate_hz,
        scenario.q_seed,
    )


@pytest.fixture(scope="module")
def small_minimax(small):
    evaluator = evaluator_of(small)
    start = evaluator.initial()
    best, history = minimax(evaluator, start, MinimaxSettings(max_evaluations=800))
    return evaluator, start, best, history


def grid_optimum(evaluator, start, count, centre=(0.0, 0.0), half=1.0):
    """Dense grid over the two free coordinates (in fractions of their bound)."""
    best = (np.inf, None)
    axes = [np.clip(np.linspace(c - half, c + half, count), -1, 1) for c in centre]
    for x in axes[0]:
        for y in axes[1]:
            u = [u_i.copy() for u_i in start.u]
            for (i, j), value in zip(FREE, (x, y)):
                u[i][j] = value * evaluator.volumes[i].upper[j]
            candidate = evaluator.evaluate(u, base=start)
            if candidate.feasibility.ok:
                best = min(best, (candidate.cost, (x, y)))
    return best


def test_two_parameter_optimum_matches_a_dense_grid(small):
    volumes = [
        Restricted(v, [j for i, j in FREE if i == index]) for index, v in enumerate(small.volumes)
    ]
    evaluator = evaluator_of(small, volumes)
    start = evaluator.initial()
    coarse, where = grid_optimum(evaluator, start, 21)
    fine, _ = grid_optimum(evaluator, start, 21, centre=where, half=0.1)
    best, history = minimax(evaluator, start, MinimaxSettings(max_evaluations=400))
    assert best.feasibility.ok
    assert best.cost <= fine * 1.01, (best.cost, fine, coarse)
    assert history[0] == start.cost and history[-1] == best.cost


def test_max_jerk_agrees_with_third_differences(small, small_minimax):
    _, start, best, _ = small_minimax
    assert best.cost < 0.9 * start.cost
    assert third_difference_jerk(best.trajectory, small.sample_rate_hz) == pytest.approx(
        best.cost, rel=0.03
    )


def test_via_points_inside_their_volumes_by_fk(small, small_minimax):
    _, _, best, _ = small_minimax
    plant = small.robot.plant
    context = plant.CreateDefaultContext()
    for volume, q in zip(small.volumes, best.q):
        plant.SetPositions(context, q)
        assert volume.contains(
            plant.CalcRelativeTransform(context, plant.world_frame(), small.robot.tool_frame)
        )
    assert best.feasibility.ok


@pytest.mark.parametrize("budget", [60, 150, 250, 400])
def test_evaluation_budget_is_kept(small, budget):
    """Evaluations plus 8 per exact Jacobian (docs/methods.md) within max_evaluations,
    also when a finite-difference recovery runs near the end of the budget."""
    evaluator = evaluator_of(small)
    start = evaluator.initial()
    before = evaluator.evaluations + 8 * evaluator.jacobians
    minimax(evaluator, start, MinimaxSettings(max_evaluations=budget))
    assert evaluator.evaluations + 8 * evaluator.jacobians - before <= budget


def test_law_optimised_jointly_stays_a_motion_law(small):
    evaluator = evaluator_of(small)
    start = evaluator.initial()
    best, _ = minimax(evaluator, start, MinimaxSettings(max_evaluations=600), law_nodes=7)
    law = best.trajectory.motion_law
    assert isinstance(law, dr.Nodes) and law.values.size == 7
    t = np.linspace(0.0, law.duration, 4001)
    s, sd = law.evaluate(t)[:2]
    assert s[0] == pytest.approx(0.0, abs=1e-12) and s[-1] == pytest.approx(1.0, abs=1e-12)
    assert abs(sd[0]) < 1e-12 and abs(sd[-1]) < 1e-12 and np.all(np.diff(s) >= -1e-12)
    # the cost claimed is that law's cost on that path, rebuilt from its configurations
    rebuilt = dr.build_trajectory(small.robot, best.q, law, small.sample_rate_hz)
    assert np.max(np.abs(rebuilt.sample(small.sample_rate_hz).qddd)) == pytest.approx(
        best.cost, rel=1e-9
    )
    assert best.cost < start.cost


def test_case_c_scenario_optimises_the_law_with_the_path():
    scenario = dr.load_scenario(dr.bundled_scenario("carm_case_c"))
    assert scenario.optimizer.method == "minimax" and scenario.optimizer.motion_law.jointly
    result = dr.optimize(scenario, max_evaluations=200)
    assert result.motion_law.kind == "nodes" and result.cost < result.initial_cost
    assert result.motion_law_history is None  # no law-first search, unlike case B


def test_jointly_needs_a_method_that_can(small):
    import dataclasses

    optimizer = dataclasses.replace(
        small.optimizer, motion_law=dr.scenario.MotionLawSearchSpec(nodes=7, jointly=True)
    )
    scenario = dr.Scenario.from_parts(
        small.robot, small.q_seed, small.volumes, small.motion_law, optimizer=optimizer
    )
    with pytest.raises(dr.DrakeRelaxError, match=r"jointly: method 'rubber_band' cannot"):
        dr.optimize(scenario, "rubber_band")


def test_random_starts_lie_in_the_shrunk_parameter_sets(small):
    starts = random_starts(small.volumes, 20, 0.5, seed=3)
    for u in starts:
        for volume, u_i in zip(small.volumes, u):
            np.testing.assert_allclose(volume.project(u_i), u_i)
            assert np.all(np.abs(u_i) <= 0.5 * volume.upper + 1e-15)
    again = random_starts(small.volumes, 20, 0.5, seed=3)
    assert all(np.array_equal(a, b) for s, t in zip(starts, again) for a, b in zip(s, t))


def test_global_is_reproducible_and_no_worse_than_its_first_local_run(small):
    settings = dict(strategy="restarts", restarts=2, max_evaluations=900)
    first = dr.optimize(small, "global", **settings)
    second = dr.optimize(small, "global", **settings)
    assert first.cost == second.cost
    np.testing.assert_array_equal(
        np.array([p.q for p in first.via_points]), np.array([p.q for p in second.via_points])
    )
    assert first.iterations == 3  # the nominal start and two random ones
    assert first.cost <= first.history[1]


def test_global_cma_strategy_runs_seeded(small):
    settings = dict(strategy="cma", max_evaluations=150, polish=False)
    first = dr.optimize(small, "global", **settings)
    second = dr.optimize(small, "global", **settings)
    assert first.cost == second.cost <= first.initial_cost


def test_global_restarts_on_an_executor_match_the_sequential_run(tmp_path):
    path = tmp_path / "small.yaml"
    path.write_text(small_carm_yaml())
    scenario = dr.load_scenario(path)
    settings = dict(strategy="restarts", restarts=1, max_evaluations=700)
    sequential = dr.optimize(scenario, "global", **settings)
    with concurrent.futures.ProcessPoolExecutor(1) as executor:
        parallel = dr.optimize(scenario, "global", executor=executor, **settings)
    assert parallel.cost == pytest.approx(sequential.cost, rel=1e-9)
