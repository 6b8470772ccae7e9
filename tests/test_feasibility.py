"""Feasibility: violations re-derived from finite differences of the trajectory and
limits read from the URDF."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

import drakerelax as dr
from drakerelax.robot import models_dir

URDF = models_dir() / "robots" / "carm_robot.urdf"
RATE = 250.0


def urdf_velocity_limits():
    limits = {}
    for joint in ET.parse(URDF).getroot().iter("joint"):
        if joint.get("type") == "revolute":
            limits[joint.get("name")] = float(joint.find("limit").get("velocity"))
    return limits


def fd_velocity(trajectory, t, j, h=1e-5):
    """Central difference of q_j at times t, from positions only."""
    return (trajectory.positions(t + h)[:, j] - trajectory.positions(t - h)[:, j]) / (2 * h)


@pytest.fixture(scope="module")
def fast(carm, via_q):
    trajectory = dr.build_trajectory(carm, via_q, dr.Trapezoidal(3.0, 0.2, 11), RATE)
    samples = trajectory.sample(RATE)
    return trajectory, samples, dr.check_limits(samples, carm)


def test_too_fast_law_reports_the_broken_velocity_limit(carm, fast):
    trajectory, samples, feasibility = fast
    assert not feasibility.ok
    velocity = [v for v in feasibility.violations if v.kind == "velocity"]
    assert velocity
    urdf = urdf_velocity_limits()
    for v in velocity:
        j = carm.joint_names.index(v.joint)
        assert abs(v.limit) == pytest.approx(urdf[v.joint], abs=1e-12)
        assert np.any(np.isclose(samples.t, v.time, atol=1e-12))  # a grid time
        speed = fd_velocity(trajectory, np.array([v.time]), j)[0]
        assert speed == pytest.approx(v.value, rel=1e-6)
        assert np.sign(speed) == np.sign(v.limit)
        assert abs(speed) > urdf[v.joint]


def test_every_velocity_excess_is_reported(carm, fast):
    """Each joint whose FD speed exceeds its URDF limit somewhere on the grid has a
    reported violation whose time lies in that excess run, at its worst sample."""
    trajectory, samples, feasibility = fast
    urdf = urdf_velocity_limits()
    t = samples.t[1:-1]
    found = 0
    for j, name in enumerate(carm.joint_names):
        speed = fd_velocity(trajectory, t, j)
        for sign in (+1, -1):
            over = sign * speed > urdf[name] * (1 + 1e-6)
            if not over.any():
                continue
            found += 1
            reported = [
                v
                for v in feasibility.violations
                if v.kind == "velocity" and v.joint == name and np.sign(v.limit) == sign
            ]
            assert reported, (name, sign)
            worst = t[np.argmax(sign * speed)]
            assert any(abs(v.time - worst) < 1e-9 for v in reported)
    assert found >= 1
    # Measured: joint_a4 peaks at 7.69 rad/s (3.2x its 2.37 rad/s), joint_a6 at -6.52
    # rad/s (1.8x its 3.60 rad/s).


def test_slow_law_has_no_violations(carm, via_q):
    trajectory = dr.build_trajectory(carm, via_q, dr.Trapezoidal(20.0, 0.2, 11), RATE)
    samples = trajectory.sample(RATE)
    feasibility = dr.check_limits(samples, carm)
    assert feasibility.ok and feasibility.violations == []
    # Independently: FD speeds and accelerations are inside the limits.
    urdf = urdf_velocity_limits()
    t = samples.t[1:-1]
    h = 1e-4
    for j, name in enumerate(carm.joint_names):
        assert np.max(np.abs(fd_velocity(trajectory, t, j))) < urdf[name]
        q = [trajectory.positions(t + k * h)[:, j] for k in (-1, 0, 1)]
        acceleration = (q[0] - 2 * q[1] + q[2]) / h**2
        assert np.max(np.abs(acceleration)) < carm.acceleration_limits[j]
        assert np.all(samples.q[:, j] >= carm.position_lower[j])
        assert np.all(samples.q[:, j] <= carm.position_upper[j])


def _quiet_samples(carm, n=100):
    t = np.arange(n) / 100.0
    zeros = np.zeros((n, carm.num_positions))
    return dr.Samples(t, zeros.copy(), zeros.copy(), zeros.copy(), zeros.copy(), carm.joint_names)


def test_single_spike_gives_one_violation(carm):
    samples = _quiet_samples(carm)
    limit = urdf_velocity_limits()["joint_a3"]
    j = carm.joint_names.index("joint_a3")
    samples.qd[37, j] = 1.5 * limit
    assert dr.check_limits(_quiet_samples(carm), carm).ok
    (v,) = dr.check_limits(samples, carm).violations
    assert (v.kind, v.joint) == ("velocity", "joint_a3")
    assert v.time == pytest.approx(0.37, abs=1e-12)
    assert v.value == 1.5 * limit and v.limit == pytest.approx(limit, abs=1e-12)


def test_a_run_is_one_violation_at_its_worst_sample(carm):
    samples = _quiet_samples(carm)
    j = carm.joint_names.index("joint_a5")
    limit = carm.acceleration_limits[j]
    samples.qdd[50:55, j] = -limit * np.array([1.1, 1.3, 1.6, 1.2, 1.05])
    samples.qdd[80, j] = -limit * 0.999  # within the limit
    (v,) = dr.check_limits(samples, carm).violations
    assert (v.kind, v.joint) == ("acceleration", "joint_a5")
    assert v.time == pytest.approx(0.52, abs=1e-12)
    assert v.value == pytest.approx(-1.6 * limit) and v.limit == -limit
