"""The global layer's strategies: basin hopping and every IK branch, checked against a
plain minimax run, the branches listed independently, and the jerk by third differences."""

import concurrent.futures

import numpy as np
import pytest
from small_case import small_carm_yaml, third_difference_jerk

import drakerelax as dr
from drakerelax.scenario import scenario_from_yaml
from drakerelax.scenario.seed import seed_branches
from drakerelax.search.basin_hopping import hop
from drakerelax.search.core import JACOBIAN_EVALUATIONS
from drakerelax.search.warm_start import StartPoint

LOCAL = "optimizer: {minimax: {max_evaluations: 150}}"


def small_yaml():
    return small_carm_yaml().replace("optimizer: {iterations: 2, initial_step: 0.25}", LOCAL)


@pytest.fixture(scope="module")
def small_local():
    return scenario_from_yaml(small_yaml(), ".")


def test_a_hop_stays_in_the_volumes_within_its_fraction(small_local):
    rng = np.random.default_rng(0)
    volumes = small_local.volumes
    base = StartPoint(u=[0.3 * v.upper for v in volumes], q=None, law_values=None, source="")
    law = np.linspace(0, 1, 9) ** 1.5
    for fraction in (0.05, 0.25):
        point = hop(base, volumes, fraction, rng, law)
        for volume, u, u0 in zip(volumes, point.u, base.u):
            np.testing.assert_allclose(volume.project(u), u, atol=1e-15)
            # Projection onto a convex set never moves a point farther from one inside it.
            span = volume.upper - volume.lower
            assert np.linalg.norm(u - u0) <= fraction * np.linalg.norm(span) + 1e-12
        values = point.law_values
        assert values[0] == 0 and values[-1] == 1 and np.all(np.diff(values) >= 0)
        assert np.max(np.abs(values - law)) <= fraction / 8 + 1e-12


def test_basin_hopping_is_seeded_and_no_worse_than_its_first_minimax(small_local):
    settings = dict(strategy="basin_hopping", max_evaluations=700, hop_evaluations=150)
    first = dr.optimize(small_local, "global", **settings)
    again = dr.optimize(small_local, "global", **settings)
    plain = dr.optimize(small_local, "minimax", max_evaluations=150)
    assert first.cost == again.cost
    assert first.cost <= plain.cost
    # The budget counts a Jacobian as minimax does (8 evaluations), at most one hop's
    # admission over.
    assert first.evaluations + JACOBIAN_EVALUATIONS * first.jacobians <= 700 + 150
    assert first.jacobians > 0
    assert np.all(np.diff(first.history) <= 0) and first.history[-1] == first.cost
    assert any("basin_hopping" in note and "hops" in note for note in first.notes)
    assert first.feasible
    assert third_difference_jerk(first.trajectory, 250.0) == pytest.approx(first.cost, rel=0.03)


def test_branches_optimises_every_branch_whose_nominal_chain_is_feasible(small_local):
    result = dr.optimize(small_local, "global", strategy="branches", max_evaluations=600)
    branches = seed_branches(
        small_local.robot,
        small_local.volumes,
        small_local.motion_law,
        small_local.cost,
        small_local.sample_rate_hz,
    )
    good = [b for b in branches if b.reaches and b.feasible]
    assert good
    assert f"{len(good)} of {len(branches)} IK branches optimised" in " ".join(result.notes)
    assert result.iterations == len(good)
    assert result.cost <= min(b.cost for b in good)
    # The result lies on one of those branches: its first configuration is nearer that
    # branch's nominal one than any other branch's.
    q0 = result.via_points[0].q
    nearest = min(branches, key=lambda b: np.max(np.abs(b.q0 - q0)))
    assert nearest in good


def test_basin_hopping_on_an_executor_matches_the_sequential_run(tmp_path):
    path = tmp_path / "small.yaml"
    path.write_text(small_yaml())
    scenario = dr.load_scenario(path)
    settings = dict(strategy="basin_hopping", max_evaluations=500, hop_evaluations=150)
    settings["hop_batch"] = 2
    sequential = dr.optimize(scenario, "global", **settings)
    with concurrent.futures.ProcessPoolExecutor(1) as executor:
        parallel = dr.optimize(scenario, "global", executor=executor, **settings)
    assert parallel.cost == pytest.approx(sequential.cost, rel=1e-6)


def test_an_unknown_strategy_is_a_one_line_error(small_local):
    with pytest.raises(dr.DrakeRelaxError, match=r"strategy: unknown strategy 'hops'"):
        dr.optimize(small_local, "global", strategy="hops")
