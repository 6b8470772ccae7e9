"""Approach and retract moves (ruckig): limits by finite differences of the exported
trajectory.csv, exact ends at rest, and the ``--with-approach`` command line."""

import csv
import json

import numpy as np
import pytest
from small_case import small_carm_yaml

from drakerelax.cli import main
from drakerelax.trajectory import JointMove

CARM_VELOCITY = np.array([1.832596, 1.762783, 1.867502, 2.373648, 2.251475, 3.595378])
CARM_ACCELERATION = np.array([2.5, 2.5, 2.5, 7.0, 7.0, 10.0])
JERK = np.array([10.0, 10.0, 10.0, 30.0, 30.0, 40.0])
HOME = np.array([-0.154, 0.002, 0.127, -0.814, -0.171, 1.483])
RATE = 250.0
DT = 1.0 / RATE
#: Relative slack for round-off in the differences (17-digit CSV, dt³ = 6.4e-8 s³).
SLACK = 1e-6


def with_home(text):
    old = "  acceleration_limits: [2.5, 2.5, 2.5, 7.0, 7.0, 10.0]\n"
    assert old in text
    return text.replace(old, old + f"  jerk_limits: {JERK.tolist()}\n  home: {HOME.tolist()}\n")


def assert_within_limits_by_differences(q, jerk_limits):
    """Divided differences are averages of q̇, q̈, q⃛ over their stencils (with
    non-negative B-spline weights), so a move within limits has them within limits."""
    d1 = np.diff(q, axis=0) / DT
    d2 = np.diff(q, 2, axis=0) / DT**2
    d3 = np.diff(q, 3, axis=0) / DT**3
    assert np.all(np.abs(d1) <= CARM_VELOCITY * (1 + SLACK))
    assert np.all(np.abs(d2) <= CARM_ACCELERATION * (1 + SLACK))
    assert np.all(np.abs(d3) <= jerk_limits * (1 + SLACK) + 1e-6)


def assert_at_rest(q_end_rows, jerk_limits, at_end=True):
    """At rest with zero acceleration at one end: |q̇(τ)| ≤ J τ²/2 from that end, so the
    first difference there is at most J dt²/6 and the second at most J dt."""
    rows = q_end_rows if at_end else q_end_rows[::-1]
    assert np.all(np.abs(rows[-1] - rows[-2]) / DT <= jerk_limits * DT**2 / 6 * (1 + SLACK) + 1e-9)
    assert np.all(np.abs(rows[-1] - 2 * rows[-2] + rows[-3]) / DT**2 <= jerk_limits * DT + 1e-6)


@pytest.fixture(scope="module")
def program_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("approach")
    scenario = folder / "small.yaml"
    scenario.write_text(with_home(small_carm_yaml()))
    out = folder / "out"
    code = main(
        ["optimize", str(scenario), "--iterations", "0", "--out", str(out), "--with-approach"]
    )
    assert code == 0
    with open(out / "trajectory.csv") as stream:
        rows = list(csv.reader(stream))
    via = json.loads((out / "via_points.json").read_text())
    summary = json.loads((out / "summary.json").read_text())
    return rows, via, summary


def test_csv_layout(program_files):
    rows, _, summary = program_files
    header = rows[0]
    assert header[0] == "t" and header[-1] == "segment" and len(header) == 8
    t = np.array([float(r[0]) for r in rows[1:]])
    assert t[0] == 0.0 and np.allclose(np.diff(t), DT, rtol=0, atol=1e-9)
    names = [r[-1] for r in rows[1:]]
    # approach, motion, retract, in that order, each one contiguous run
    runs = [n for k, n in enumerate(names) if k == 0 or n != names[k - 1]]
    assert runs == ["approach", "motion", "retract"]
    assert [s["name"] for s in summary["segments"]] == runs
    motion = summary["segments"][1]
    assert motion["duration_s"] == summary["duration_s"]


def split(rows):
    q = np.array([[float(v) for v in r[1:-1]] for r in rows[1:]])
    names = np.array([r[-1] for r in rows[1:]])
    return q, names


def test_approach_within_limits_and_ends_at_first_via_at_rest(program_files):
    rows, via, _ = program_files
    q, names = split(rows)
    approach = q[names == "approach"]
    assert np.array_equal(approach[0], HOME)
    assert np.array_equal(approach[-1], np.array(via[0]["q"]))  # exactly
    assert_within_limits_by_differences(approach, JERK)
    assert_at_rest(approach, JERK, at_end=True)
    assert_at_rest(approach, JERK, at_end=False)


def test_retract_within_limits_and_starts_at_last_via_at_rest(program_files):
    rows, via, _ = program_files
    q, names = split(rows)
    retract = q[names == "retract"]  # its first row is the junction with the motion
    assert np.array_equal(retract[0], np.array(via[-1]["q"]))
    assert np.array_equal(retract[-1], HOME)
    assert_within_limits_by_differences(retract, JERK)
    assert_at_rest(retract, JERK, at_end=False)
    assert_at_rest(retract, JERK, at_end=True)


def test_random_moves_within_limits():
    rng = np.random.default_rng(0)
    for _ in range(20):
        q0, q1 = rng.uniform(-1.0, 1.0, (2, 6))
        move = JointMove(q0, q1, CARM_VELOCITY, CARM_ACCELERATION, JERK, time_step=DT)
        steps = move.duration / DT
        assert abs(steps - round(steps)) < 1e-9  # a whole number of samples
        t = np.arange(round(steps) + 1) * DT
        q = move.evaluate(t)[0]
        assert not np.any(np.isnan(q))
        assert np.array_equal(q[0], q0) and np.array_equal(q[-1], q1)
        assert_within_limits_by_differences(q, JERK)
        # phase-synchronised: a straight line in joint space
        direction = (q - q0) @ (q1 - q0) / np.dot(q1 - q0, q1 - q0)
        assert np.allclose(q, q0 + direction[:, None] * (q1 - q0), atol=1e-9)


def test_with_approach_needs_home(tmp_path, capsys):
    scenario = tmp_path / "small.yaml"
    scenario.write_text(small_carm_yaml())
    code = main(
        [
            "optimize",
            str(scenario),
            "--iterations",
            "0",
            "--out",
            str(tmp_path / "out"),
            "--with-approach",
        ]
    )
    assert code == 2
    assert "robot.home" in capsys.readouterr().err
