"""Evaluation of a candidate path: volume parameters u → IK → trajectory → cost, limits.

The optimiser changes one via-point at a time, so an evaluation re-solves only the IK
of the via-points whose parameters differ from a base evaluation (warm-started from the
base's solution there, which keeps the IK branch), and reuses the rest. Everything
after IK is vectorised numpy.
"""

from dataclasses import dataclass

import numpy as np

from drakerelax.check.limits import check_limits
from drakerelax.ik import solve_via_point
from drakerelax.trajectory.builder import build_trajectory


@dataclass
class Evaluation:
    """One evaluated path.

    Attributes
    ----------
    u : list of ndarray
        Parameters of each volume.
    q : ndarray, shape (n, nq)
        IK solution at each via-point.
    trajectory : JointTrajectory
    samples : Samples
        The trajectory on the cost grid.
    cost : float
    feasibility : Feasibility
    """

    u: list
    q: np.ndarray
    trajectory: object
    samples: object
    cost: float
    feasibility: object


class Evaluator:
    """Evaluates paths of a scenario and counts the evaluations and IK solves.

    Parameters
    ----------
    robot : Robot
    volumes : list of ViaVolume
    motion_law : MotionLaw
    cost : callable
        ``cost(samples) -> float``.
    sample_rate_hz : float
    q_seed : array-like, shape (nq,)
        Warm start of the first via-point's IK.
    resolution : Resolution, optional
        Resolutions of the trajectory builder.
    """

    def __init__(self, robot, volumes, motion_law, cost, sample_rate_hz, q_seed, resolution=None):
        self.robot = robot
        self.volumes = volumes
        self.motion_law = motion_law
        self.cost = cost
        self.sample_rate_hz = float(sample_rate_hz)
        self.q_seed = np.asarray(q_seed, float)
        self.resolution = resolution
        self.evaluations = 0
        self.ik_solves = 0

    @classmethod
    def of(cls, scenario):
        """The evaluator of a :class:`~drakerelax.scenario.Scenario`'s problem."""
        return cls(
            scenario.robot,
            scenario.volumes,
            scenario.motion_law,
            scenario.cost,
            scenario.sample_rate_hz,
            scenario.q_seed,
        )

    def nominal_parameters(self):
        return [volume.nominal_parameters for volume in self.volumes]

    def solve_ik(self, u, base=None):
        """IK at every via-point; only those whose u differs from ``base`` are solved."""
        q = []
        for index, (volume, u_i) in enumerate(zip(self.volumes, u)):
            if base is not None and np.array_equal(u_i, base.u[index]):
                q.append(base.q[index])
                continue
            if base is not None:
                warm_start = base.q[index]
            else:
                warm_start = q[-1] if q else self.q_seed
            q.append(solve_via_point(self.robot, volume, u_i, warm_start, index))
            self.ik_solves += 1
        return np.array(q)

    def evaluate(self, u, base=None):
        """Evaluate the path with parameters ``u`` (one array per volume).

        Raises
        ------
        IKError
            When a via-point cannot be reached.
        """
        u = [np.asarray(u_i, float) for u_i in u]
        q = self.solve_ik(u, base)
        trajectory = build_trajectory(
            self.robot, q, self.motion_law, self.sample_rate_hz, self.resolution
        )
        if getattr(self.motion_law, "needs_path_length", False):
            # s_curve: bound once, to the first (nominal) path's length; see s_curve.py.
            self.motion_law = self.motion_law.for_path_length(trajectory.path_length)
            trajectory = trajectory.with_motion_law(self.motion_law)
        return self._score(u, q, trajectory)

    def evaluate_motion_law(self, motion_law, base):
        """The base path under another motion law of the same duration (no IK)."""
        return self._score(base.u, base.q, base.trajectory.with_motion_law(motion_law))

    def _score(self, u, q, trajectory):
        samples = trajectory.sample(self.sample_rate_hz)
        self.evaluations += 1
        return Evaluation(
            u, q, trajectory, samples, self.cost(samples), check_limits(samples, self.robot)
        )

    def initial(self):
        """The nominal path: every volume at u = 0, IK chained from ``q_seed``."""
        return self.evaluate(self.nominal_parameters())
