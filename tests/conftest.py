"""Shared fixtures: the two robots, the small C-arm arc, the case-A arc and its initial IK
solutions."""

import numpy as np
import pytest
from small_case import small_carm_yaml

import drakerelax as dr
from drakerelax.evaluation.evaluator import Evaluator

CARM_URL = "package://drakerelax/robots/carm_robot.urdf"
UR5E_URL = "package://drakerelax/robots/ur5e.urdf"
CARM_ACCELERATION_LIMITS = [2.5, 2.5, 2.5, 7.0, 7.0, 10.0]
#: A reachable UR5e configuration, away from singularities.
UR5E_Q = np.array([0.3, -1.2, 1.4, -1.8, -1.5, 0.2])


@pytest.fixture(scope="module")
def carm():
    return dr.Robot(CARM_URL, "xray_source", acceleration_limits=CARM_ACCELERATION_LIMITS)


@pytest.fixture(scope="module")
def ur5e():
    return dr.Robot(UR5E_URL, "tool0")


@pytest.fixture(scope="module")
def small():
    """The small C-arm arc of tests/small_case.py: 7 cones from −30° to +30°, T = 4 s."""
    return dr.scenario_from_yaml(small_carm_yaml())


@pytest.fixture(scope="session")
def case_a():
    """The bundled case-A scenario (robot, 21 cone volumes, q_seed, trapezoidal law)."""
    return dr.load_scenario(dr.bundled_scenario("carm_case_a"))


@pytest.fixture(scope="session")
def arc_volumes(case_a):
    return case_a.volumes


@pytest.fixture(scope="session")
def q_seed(case_a):
    return case_a.q_seed


@pytest.fixture(scope="session")
def motion_law(case_a):
    return case_a.motion_law


@pytest.fixture(scope="session")
def initial(case_a):
    """The nominal path: every via-volume at u = 0, IK chained from q_seed."""
    evaluator = Evaluator.of(case_a)
    return evaluator.initial()


@pytest.fixture(scope="session")
def via_q(initial):
    """The 21 initial via-point configurations, shape (21, 6)."""
    q = np.asarray(initial.q, float)
    assert q.shape == (21, 6)
    return q
