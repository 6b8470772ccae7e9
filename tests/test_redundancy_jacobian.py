"""The exact Jacobian of minimax on a redundant arm (``robot.redundancy``), re-derived.

A via-point holds the redundant joint at its last coordinate and IK solves the other six,
so dq/du comes from the 6 × 6 tool Jacobian without that joint's column
(:func:`drakerelax.robot.ik_tangents.ik_tangents`). Checked here against central
differences of real IK solves at random interior points of both 7-joint fixtures
(tests/redundant_arms.py): the locked closed form the scenario uses (tilting stand), and
for the forearm yaw a Drake InverseKinematics written here, with the pose as exact
equality constraints and the joint pinned by its bounds (the project's own Drake IK
solves to 1e-7 m, too loose for differences). Forward kinematics of every solution
re-derives the pose it was asked for. Then the whole model's jerk and limit rows against
central differences of evaluations (as tests/test_jacobian.py on case A), and minimax on
the fixture taking the exact path, its result re-derived from its files.
"""

import numpy as np
import pytest
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import SnoptSolver, SolverOptions
from redundant_arms import redundant_scenario
from test_jacobian import TOL, column_error, compare, interior_point

import drakerelax as dr
from drakerelax.robot.ik import solve_via_point
from drakerelax.robot.ik_tangents import ik_tangents, ik_tangents_many
from drakerelax.search.linear_model import analytic_model
from drakerelax.search.parameter_sets import StepSpace

FIXTURES = {
    "stand": dict(kind="stand", joint="tilt", base_frame="stand"),
    "yaw": dict(kind="yaw", joint="yaw", base_frame="base_link", cones=4),
}


@pytest.fixture(scope="module", params=sorted(FIXTURES))
def free(request, tmp_path_factory):
    spec = FIXTURES[request.param]
    return request.param, redundant_scenario(
        tmp_path_factory.mktemp(request.param), tolerance_deg=8, **spec
    )


def evaluator_of(scenario):
    evaluator = dr.Evaluator.of(scenario)
    evaluator.clearance = None  # jerk and limit rows (the fixture's own check is off)
    return evaluator


def exact_drake_ik(robot, X_WG, joint, value, q_initial):
    """q with the tool at X_WG and q[joint] = value (SNOPT, tolerances 1e-12)."""
    plant, W = robot.plant, robot.plant.world_frame()
    ik = InverseKinematics(plant, with_joint_limits=True)
    # Three points of the tool frame, measured in the target frame T: the origin at T's,
    # a point on z on T's z axis, a point on x in T's xz plane (six equalities: the pose;
    # an orientation constraint of angle 0 has no useful gradient at its solution).
    lever = 0.5
    for p_G, lower, upper in (
        (np.zeros(3), np.zeros(3), np.zeros(3)),
        ([0.0, 0.0, lever], [0.0, 0.0, 0.0], [0.0, 0.0, 2 * lever]),
        ([lever, 0.0, 0.0], [0.0, 0.0, -lever], [2 * lever, 0.0, lever]),
    ):
        ik.AddPositionConstraint(robot.tool_frame, p_G, W, X_WG, lower, upper)
    prog = ik.get_mutable_prog()
    prog.AddBoundingBoxConstraint(value, value, ik.q()[joint])
    solver = SnoptSolver()
    options = SolverOptions()
    for name in ("Major feasibility tolerance", "Major optimality tolerance"):
        options.SetOption(solver.solver_id(), name, 1e-12)
    result = solver.Solve(prog, q_initial, options)
    assert result.is_success(), result.get_solution_result()
    return result.GetSolution(ik.q())


def test_ik_tangents_match_central_differences_of_the_ik(free):
    name, scenario = free
    robot = scenario.robot
    evaluator = evaluator_of(scenario)
    base = evaluator.initial()
    rng = np.random.default_rng(7)
    # The closed form to round-off: a small step; SNOPT to 1e-12: a larger one.
    step, tol = (1e-5, 1e-6) if name == "stand" else (1e-4, 1e-5)
    for i, volume in enumerate(scenario.volumes):
        joint = volume.joint_index
        free_coordinates = [
            j for j in range(volume.num_parameters) if volume.upper[j] > volume.lower[j]
        ]
        assert free_coordinates[-1] == volume.num_parameters - 1  # the joint's offset

        def solve(u, volume=volume, i=i, joint=joint):
            if name == "stand":
                q = solve_via_point(robot, volume, u, base.q[i], i)
            else:
                q = exact_drake_ik(robot, volume.pose(u), joint, volume.joint_value(u), base.q[i])
            # Drake's forward kinematics re-derives the pose and the joint asked for.
            X = robot.tool_pose(q)
            np.testing.assert_allclose(
                X.GetAsMatrix4(), volume.pose(u).GetAsMatrix4(), atol=1e-9, rtol=0
            )
            assert q[joint] == pytest.approx(volume.joint_value(u), abs=1e-12)
            return q

        u = volume.project(base.u[i] + 0.5 * rng.uniform(volume.lower, volume.upper))
        q = solve(u)
        dq = ik_tangents(robot, volume, u, q, free_coordinates)
        assert dq is not None and dq.shape == (len(free_coordinates), robot.num_positions)
        many = ik_tangents_many(robot, [volume], [u], [q], [free_coordinates])[0]
        np.testing.assert_allclose(many, dq, atol=1e-9)
        for m, j in enumerate(free_coordinates):
            h = step * (volume.upper[j] - volume.lower[j])
            plus, minus = u.copy(), u.copy()
            plus[j] += h
            minus[j] -= h
            difference = (solve(plus) - solve(minus)) / (2 * h)
            error = np.max(np.abs(dq[m] - difference)) / np.max(np.abs(difference))
            assert error < tol, (name, i, j, error)
        # The held joint moves along its own coordinate only.
        np.testing.assert_array_equal(dq[:, joint], [0.0] * (len(free_coordinates) - 1) + [1.0])


def test_seven_joints_without_a_held_joint_have_no_tangent(free):
    """The bare volume on the 7-joint arm: J is 6 × 7, its IK no function of the pose."""
    _, scenario = free
    evaluator = evaluator_of(scenario)
    base = evaluator.initial()
    bare = scenario.volumes[0].volume
    u = base.u[0][:-1]
    assert ik_tangents(scenario.robot, bare, u, base.q[0], [0, 1]) is None
    assert ik_tangents_many(scenario.robot, [bare], [u], [base.q[0]], [[0, 1]]) == [None]


def test_a_wrist_singularity_of_the_other_six_is_guarded(free):
    """joint_a5 at 0 lines up the wrist's first and last axes (a spherical wrist): the six
    other joints' Jacobian is singular there, whatever the held joint does, so the
    via-point gets no tangent (it is frozen for the step); 0.3 rad away it does."""
    _, scenario = free
    robot, volume = scenario.robot, scenario.volumes[0]
    base = dr.Evaluator.of(scenario).initial()
    coordinates = list(range(volume.num_parameters))
    for wrist, expected_none in ((0.0, True), (0.3, False)):
        q = base.q[0].copy()
        q[robot.joint_names.index("joint_a5")] = wrist
        one = ik_tangents(robot, volume, base.u[0], q, coordinates)
        many = ik_tangents_many(robot, [volume], [base.u[0]], [q], [coordinates])[0]
        assert (one is None) == expected_none and (many is None) == expected_none, wrist


def test_model_matches_central_differences_on_the_stand(monkeypatch):
    """Every column (the joint's offsets and the cones') of the jerk and limit rows
    against central differences of evaluations, at two random interior points.

    The step is 1e-3 of a range, not test_jacobian's 1e-4: the last cone's radial column
    changes the jerk little, and at 1e-4 its quotient is round-off (its error grows as
    the step shrinks: 1.7e-3 at 1e-4, 5.6e-4 at 3e-4, 1e-5 at 1e-3). The larger step
    crosses more knots, so more rows are skipped (up to 15 %, each found from the two
    evaluations' own knots)."""
    import tempfile
    from pathlib import Path

    import test_jacobian

    monkeypatch.setattr(test_jacobian, "STEP", 1e-3)
    scenario = redundant_scenario(Path(tempfile.mkdtemp()), tolerance_deg=8, **FIXTURES["stand"])
    evaluator = evaluator_of(scenario)
    space = StepSpace(evaluator.volumes)
    offsets = [space.index[(i, v.num_parameters - 1)] for i, v in enumerate(scenario.volumes)]
    assert len(offsets) == len(scenario.volumes)
    for seed in (11, 12):
        base, _ = interior_point(evaluator, space, None, np.random.default_rng(seed))
        worst, skipped, model = compare(evaluator, space, None, base, range(space.n))
        assert not model.frozen.any()
        assert np.all(worst < TOL), worst
        assert np.all(skipped < 0.2), skipped


def test_model_with_drake_ik_converges_to_central_differences(tmp_path):
    """The forearm yaw (Drake IK pinned, solved to 1e-7 m): the differences approach the
    exact redundancy columns as the step shrinks (as the seam's in test_jacobian)."""
    scenario = redundant_scenario(tmp_path, tolerance_deg=8, **FIXTURES["yaw"])
    evaluator = evaluator_of(scenario)
    space = StepSpace(evaluator.volumes)
    base = evaluator.initial()
    model = analytic_model(evaluator, space, None, base, limit_fraction=0.3)
    assert not model.frozen.any()
    for i in (0, len(scenario.volumes) - 1):
        k = space.index[(i, scenario.volumes[i].num_parameters - 1)]
        values = []
        for h in (2e-2, 1e-2):
            values.append(column_error(evaluator, space, base, model, k, h))
        assert values[1] < 0.6 * values[0] or values[1] < 1e-3, (k, values)


def test_minimax_takes_the_exact_path_and_stays_feasible(tmp_path):
    scenario = redundant_scenario(tmp_path, tolerance_deg=8, **FIXTURES["stand"])
    result = dr.optimize(scenario, "minimax", max_evaluations=80)
    assert not [n for n in result.notes if "finite-difference Jacobian" in n], result.notes
    assert result.jacobians > 0
    assert result.cost < result.initial_cost
    assert max(abs(p.u[-1]) for p in result.via_points) > 1e-6  # the joint was moved
    result.save(tmp_path / "out")
    report = dr.testing.check_result(scenario, tmp_path / "out")
    assert report.ok, report.findings


def test_seven_joints_without_redundancy_fall_back(tmp_path):
    scenario = redundant_scenario(tmp_path, tolerance_deg=None, **FIXTURES["stand"])
    assert scenario.robot.num_positions == 7
    result = dr.optimize(scenario, "minimax", max_evaluations=12)
    assert any("finite-difference Jacobians (the arm is not six-jointed" in n for n in result.notes)
    assert result.jacobians == 0
