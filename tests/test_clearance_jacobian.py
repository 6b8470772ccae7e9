"""The exact clearance rows of minimax (check/clearance_tangents.py), re-derived.

- The signed distances' gradients against central differences of the distances the
  search evaluates (sphere, box, cylinder; outside, inside, near faces, edges, corners).
- The spheres' centre Jacobians against Drake's ``CalcJacobianTranslationalVelocity``.
- A closed form: one sphere on a one-joint arm before a box's face, its interval bound
  and that bound's derivative in every sample's angle written out by hand.
- The patient case: the rows against central differences of the evaluated excess
  (the scenario re-evaluated at u ± h), at the start, at random interior points and
  with the law's node columns. Rows that differ, and why they are left out: the bound
  is a minimum over terms (spheres, the two ends of an interval), and where the term
  that attains it is not the same at u + h, u and u − h the difference quotient
  straddles a kink; those rows are found from the three paths' own active terms and
  skipped. At h = 1e-5 there were none (measured); every row agrees to 1e-6 of its
  column's largest entry. At h = 1e-3 a few switch, and they are the ones that differ.
- minimax on the patient case takes the exact path and its result keeps the clearance,
  by Drake's scene-graph distances on every sample of the saved trajectory.
"""

import math

import numpy as np
import pytest
from pydrake.multibody.tree import BodyIndex, JacobianWrtVariable
from small_case import POINTER_ARM, POINTER_TIP, POINTER_URDF
from test_jacobian import trial_pair

import drakerelax as dr
from drakerelax.check import clearance_kernel
from drakerelax.check.clearance import ClearanceCheck, scene_graph_clearance
from drakerelax.check.clearance_tangents import (
    ClearanceTangents,
    obstacle_gradients,
    point_steps,
)
from drakerelax.motion import nodes_from
from drakerelax.robot import chain_kernel
from drakerelax.robot.obstacles import BoxSpec, obstacle
from drakerelax.scenario import MinimaxSettings
from drakerelax.scenario.schema import ClearanceSpec
from drakerelax.search.linear_model import analytic_model
from drakerelax.search.parameter_sets import StepSpace

#: Steps of the central differences: of a point (m) and of a step variable (a range's
#: fraction). The excess is ~1e-2 m: round-off in the quotient stays ~1e-11.
POINT_STEP, STEP = 1e-6, 1e-5


def _rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


@pytest.mark.parametrize("kind", [0, 1, 2])
def test_obstacle_gradients_match_differences_of_the_distance(kind):
    rng = np.random.default_rng(kind)
    R, t = _rotation(rng), rng.normal(size=3)
    size = np.array([0.3, 0.2, 0.4])
    local = rng.uniform(-0.8, 0.8, (400, 3))
    x = local @ R.T + t

    def distance(p):
        return clearance_kernel._obstacle_distance(kind, R, t, size, p[0], p[1], p[2])

    g = obstacle_gradients(kind, R, t, size, x)
    compared = 0
    for point, gradient in zip(x, g):
        e = np.eye(3) * POINT_STEP
        cd = np.array([(distance(point + h) - distance(point - h)) / (2 * POINT_STEP) for h in e])
        # A point within the step of a kink (where two faces' distances tie inside the
        # solid, or the nearest feature changes outside) has no derivative there.
        plus = np.array([obstacle_gradients(kind, R, t, size, [point + h])[0] for h in e])
        minus = np.array([obstacle_gradients(kind, R, t, size, [point - h])[0] for h in e])
        if np.abs(plus - minus).max() > 1e-3:
            continue
        compared += 1
        np.testing.assert_allclose(gradient, cd, atol=1e-6)
        assert abs(np.linalg.norm(gradient) - 1.0) < 1e-12  # a distance's gradient
    assert compared > 350


@pytest.fixture(scope="module")
def patient():
    scenario = dr.load_scenario(dr.bundled_scenario("carm_patient"))
    return scenario, dr.Evaluator.of(scenario)


def test_centre_jacobians_match_drake(patient):
    scenario, evaluator = patient
    model = evaluator.clearance.model
    plant, context = scenario.robot.plant, scenario.robot.context
    W = plant.world_frame()
    rng = np.random.default_rng(1)
    Q = rng.uniform(-1.5, 1.5, (4, plant.num_positions()))
    R, p = (np.ascontiguousarray(a) for a in model._body_poses(Q))
    centres = clearance_kernel.place(R, p, model._body_of, model._centre_B)
    for s in rng.choice(len(model.radii), 12, replace=False):
        body, local = model._body_of[s], model._centre_B[s]
        out, jac = np.empty((len(Q), 3)), np.empty((len(Q), 3, Q.shape[1]))
        chain_kernel.position_jacobians(*point_steps(model, body, local), Q, out, jac)
        frame = plant.get_body(BodyIndex(model.bodies[body])).body_frame()
        for k, q in enumerate(Q):
            plant.SetPositions(context, q)
            expected = plant.CalcJacobianTranslationalVelocity(
                context, JacobianWrtVariable.kQDot, frame, local, W, W
            )
            np.testing.assert_allclose(jac[k], expected, atol=1e-12)
            np.testing.assert_allclose(out[k], centres[k, s], atol=1e-12)


#: A one-joint arm (z axis) with a sphere of radius TIP_R at ARM from the axis, and a box
#: whose face y = FACE_Y the sphere passes in front of (|x| < the box's half width).
ARM, TIP_R, FACE_Y = POINTER_ARM, POINTER_TIP, 1.0
POINTER = POINTER_URDF


def test_one_sphere_before_a_box_in_closed_form(tmp_path):
    path = tmp_path / "pointer.urdf"
    path.write_text(POINTER)
    box = BoxSpec(name="wall", position=[0.0, FACE_Y + 0.1, 0.0], size=[0.8, 0.2, 0.6])
    robot = dr.Robot(path, "tool", base_frame="base", obstacles=[obstacle("box", box, "e")])
    margin = 0.05
    check = ClearanceCheck(robot, ClearanceSpec(min_distance=margin, self_collision=False), 25)
    t = np.linspace(0.0, 2.0, 21)
    q = math.pi / 2 + 0.35 * np.sin(1.3 * t + 0.4)  # |x| ≤ 0.8 sin 0.35 < 0.4: the face

    # The bound written out: the face's distance at the nearer end, less the radius, the
    # half chord 2 ARM sin(|Δq|/2) / 2, δ = 2 max |Δ²c| / 8 and the margin.
    def tip(q):
        return ARM * np.stack([np.cos(q), np.sin(q), np.zeros_like(q)], axis=-1)

    d = FACE_Y - ARM * np.sin(q) - TIP_R
    step = np.diff(q)
    second = tip(q[2:]) - 2 * tip(q[1:-1]) + tip(q[:-2])
    m = int(np.argmax(np.linalg.norm(second, axis=1)))
    delta = 0.25 * np.linalg.norm(second[m])
    bound = np.minimum(d[:-1], d[1:]) - ARM * np.sin(np.abs(step) / 2) - delta - margin
    intervals = np.arange(len(t) - 1)
    rows = ClearanceTangents(check, q[:, None], intervals)
    np.testing.assert_allclose(rows.excess, bound, atol=1e-12)
    # Its derivative in each sample's angle, by hand.
    expected = np.zeros((len(intervals), len(q)))
    end = np.where(d[1:] < d[:-1], intervals + 1, intervals)
    expected[intervals, end] += -ARM * np.cos(q[end])
    half = 0.5 * ARM * np.cos(step / 2) * np.sign(step)
    expected[intervals, intervals + 1] -= half
    expected[intervals, intervals] += half
    unit = second[m] / np.linalg.norm(second[m])
    for sample, weight in ((m + 2, 1.0), (m + 1, -2.0), (m, 1.0)):
        dc = ARM * np.array([-np.sin(q[sample]), np.cos(q[sample]), 0.0])
        expected[:, sample] -= 0.25 * weight * unit @ dc
    # The tangents of the rows' samples along unit changes of each sample's angle.
    tangents = (rows.rows[:, 0][None, :] == np.arange(len(q))[:, None]).astype(float)
    np.testing.assert_allclose(rows.compose(tangents), expected, atol=1e-12)
    # And central differences of the compiled bound itself.
    cd = np.empty_like(expected)
    for i in range(len(q)):
        h = np.zeros_like(q)
        h[i] = 1e-6
        plus = check.model.interval_bounds_compiled((q + h)[:, None])
        minus = check.model.interval_bounds_compiled((q - h)[:, None])
        cd[:, i] = (plus - minus) / 2e-6
    np.testing.assert_allclose(rows.compose(tangents), cd, atol=1e-7)


def _terms(evaluator, evaluation, flat):
    return ClearanceTangents(evaluator.clearance, evaluation.samples.q, flat).terms


@pytest.mark.parametrize("point", ["start", "interior 1", "interior 2", "law jointly"])
def test_patient_rows_match_central_differences(patient, point):
    _, evaluator = patient
    kept_law, law = evaluator.motion_law, None
    base = evaluator.initial()
    if point == "law jointly":  # the law's node columns too (minimax's law_nodes)
        law = nodes_from(kept_law, 11)
        evaluator.motion_law = law
        base = evaluator.evaluate_motion_law(law, base)
    space = StepSpace(evaluator.volumes, 11 if law is not None else 0)
    if point.startswith("interior"):
        rng = np.random.default_rng(int(point[-1]))
        u, _ = space.apply(base.u, None, rng.uniform(-0.3, 0.3, space.n))
        base = evaluator.evaluate(u, base)
    try:
        model = analytic_model(evaluator, space, law, base, 0.05)
        m = [kind for kind, *_ in model.limits].index("clearance")
        flat, C = model.limits[m][1], model.L[m]
        assert flat.size > 20  # rows to compare
        np.testing.assert_array_equal(model.l0[m], base.clearance[flat])
        # The bound linearised is the one the search evaluates (its active terms' values).
        at_base = ClearanceTangents(evaluator.clearance, base.samples.q, flat)
        np.testing.assert_array_equal(at_base.excess, base.clearance[flat])
        terms = at_base.terms
        compared, skipped = 0, 0
        for k in range(space.n):
            plus, minus = trial_pair(evaluator, space, law, base, k, STEP)
            cd = (plus.clearance[flat] - minus.clearance[flat]) / (2 * STEP)
            same = np.all(_terms(evaluator, plus, flat) == terms, axis=1) & np.all(
                _terms(evaluator, minus, flat) == terms, axis=1
            )
            scale = max(np.max(np.abs(cd)), 1e-12)
            np.testing.assert_allclose(C[same, k], cd[same], atol=1e-6 * scale, rtol=0)
            compared += same.sum()
            skipped += (~same).sum()
        assert compared > 0.9 * (compared + skipped)
    finally:
        evaluator.motion_law = kept_law


def test_rows_that_differ_are_switches_of_the_active_term(patient):
    """With a step of 1e-3 some intervals change their active term between u - h and
    u + h (36 of 8,946 entries at the start, measured): there the quotient is off by
    about a fifth of its column; every other entry agrees to the quotient's O(h²)."""
    _, evaluator = patient
    space = StepSpace(evaluator.volumes, 0)
    base = evaluator.initial()
    model = analytic_model(evaluator, space, None, base, 0.05)
    m = [kind for kind, *_ in model.limits].index("clearance")
    flat, C = model.limits[m][1], model.L[m]
    terms = _terms(evaluator, base, flat)
    kept, switched = [], []
    for k in range(space.n):
        trials = []
        for sign in (1, -1):
            d = np.zeros(space.n)
            d[k] = sign * 1e-3
            trials.append(evaluator.evaluate(space.apply(base.u, None, d)[0], base))
        plus, minus = trials
        cd = (plus.clearance[flat] - minus.clearance[flat]) / 2e-3
        same = np.all(_terms(evaluator, plus, flat) == terms, axis=1) & np.all(
            _terms(evaluator, minus, flat) == terms, axis=1
        )
        error = np.abs(C[:, k] - cd) / max(np.max(np.abs(cd)), 1e-12)
        kept += list(error[same])
        switched += list(error[~same])
    assert switched and max(switched) > 0.05  # the kinks are real, and found
    assert max(kept) < 1e-2 and np.median(kept) < 1e-6


def test_minimax_on_the_patient_case_takes_the_exact_path(tmp_path):
    scenario = dr.load_scenario(dr.bundled_scenario("carm_patient"))
    scenario.optimizer.minimax = MinimaxSettings(max_evaluations=150)
    result = dr.optimize(scenario, "minimax")
    assert not any("finite-difference Jacobian" in note for note in result.notes), result.notes
    assert result.jacobians > 0
    assert result.cost < result.initial_cost
    # The start collides (40.5 mm from the table against a 50 mm margin); the result
    # keeps the margin on every sample of its saved trajectory, by Drake's distances.
    result.save(tmp_path)
    rows = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1)
    t, Q = rows[:, 0], rows[:, 1 : 1 + scenario.robot.num_positions]
    margin = scenario.clearance.min_distance
    # (pairs within 2 cm of the margin: a farther one needs no distance)
    distance, _, _ = scene_graph_clearance(scenario.robot, Q, t, margin, False, 0.02)
    initial, _, _ = scene_graph_clearance(
        scenario.robot, result.initial_trajectory.positions(t), t, margin, False, 0.02
    )
    assert initial.min() < margin - 5e-3
    assert distance.min() >= margin - 1e-5
