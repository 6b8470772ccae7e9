"""Evaluation of a candidate path: volume parameters u → IK → trajectory → cost, limits.

The optimiser changes one via-point at a time, so an evaluation re-solves only the IK
of the via-points whose parameters differ from a base evaluation (warm-started from the
base's solution there, which keeps the IK branch), and reuses the rest. Everything
after IK is vectorised numpy, and :meth:`Evaluator.evaluate_many` takes many candidates
through it at once as stacked arrays.
"""

from dataclasses import dataclass

import numpy as np

from drakerelax.check.clearance import ClearanceCheck
from drakerelax.check.limits import Feasibility, check_limits, within_limits_many
from drakerelax.costs import BATCHED
from drakerelax.errors import DrakeRelaxError
from drakerelax.ik import solve_via_point
from drakerelax.trajectory.builder import Samples, build_paths, build_trajectory, sample_times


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
        Joint limits on the grid and, with a clearance model, collisions.
    clearance : ndarray or None
        With a clearance model: per interval of the search's clearance subsample, the
        lower bound of the clearance minus its margin (m; ≥ 0 keeps the margin).
    """

    u: list
    q: np.ndarray
    trajectory: object
    samples: object
    cost: float
    feasibility: object
    clearance: object = None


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
        self._law_cache = None  # (law, its values on the cost grid)
        #: Candidates per stacked pass of :meth:`evaluate_many` (benchmarks/bench_pipeline.py).
        self.chunk = 16
        #: drakerelax.check.clearance.ClearanceCheck, or None (no obstacles, no check).
        self.clearance = None

    @classmethod
    def of(cls, scenario):
        """The evaluator of a :class:`~drakerelax.scenario.Scenario`'s problem (with its
        clearance check when the scenario keeps a clearance)."""
        evaluator = cls(
            scenario.robot,
            scenario.volumes,
            scenario.motion_law,
            scenario.cost,
            scenario.sample_rate_hz,
            scenario.q_seed,
        )
        spec = getattr(scenario, "clearance", None)
        if spec is not None:
            evaluator.clearance = ClearanceCheck(scenario.robot, spec, scenario.sample_rate_hz)
        return evaluator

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
        if getattr(self.motion_law, "needs_path_length", False):
            # s_curve: bound once, to the first (nominal) path's length; see s_curve.py.
            u = [np.asarray(u_i, float) for u_i in u]
            q = self.solve_ik(u, base)
            trajectory = build_trajectory(
                self.robot, q, self.motion_law, self.sample_rate_hz, self.resolution
            )
            self.motion_law = self.motion_law.for_path_length(trajectory.path_length)
            return self._score(u, q, trajectory.with_motion_law(self.motion_law))
        return self.evaluate_many([u], base)[0]

    def evaluate_many(self, us, base=None, return_exceptions=False):
        """Evaluate many candidate paths in one pass, as :meth:`evaluate` does each.

        After the IK (candidate by candidate, each against ``base``), the paths are
        built, sampled, costed and checked as stacked arrays (candidates, samples,
        joints), with no loop over candidates or samples.

        Parameters
        ----------
        us : sequence of (list of ndarray)
            The parameters of each candidate, one array per volume.
        base : Evaluation, optional
        return_exceptions : bool
            Put the :class:`~drakerelax.errors.DrakeRelaxError` of a candidate that cannot
            be evaluated in its place instead of raising the first one.

        Returns
        -------
        list of Evaluation (or DrakeRelaxError)
        """
        if getattr(self.motion_law, "needs_path_length", False):
            self.evaluate(us[0], base)  # binds the law, as the first evaluation does
        us = [[np.asarray(u_i, float) for u_i in u] for u in us]
        results, solved, qs = [None] * len(us), [], []
        for k, u in enumerate(us):
            try:
                qs.append(self.solve_ik(u, base))
                solved.append(k)
            except DrakeRelaxError as error:
                results[k] = error
        qs = np.array(qs)
        # In chunks: one candidate's arrays are ~0.1 MB each, and a whole batch's spill
        # out of the caches (63 at once measured 1.7x slower than one by one).
        for first in range(0, len(solved), self.chunk):
            chunk = slice(first, first + self.chunk)
            self._score_many(us, solved[chunk], qs[chunk], results)
        if not return_exceptions:
            for result in results:
                if isinstance(result, DrakeRelaxError):
                    raise result
        return results

    def _law_grid(self, law):
        """t and s, ṡ, ṡ², ṡ³, s̈, s⃛ on the cost grid, each (N,) or (N, 1); cached per law."""
        if self._law_cache is None or self._law_cache[0] is not law:
            t = sample_times(law.duration, self.sample_rate_hz)
            s, sd, sdd, sddd = law.evaluate(t)
            sd_ = sd[:, None]
            self._law_cache = (law, (t, s, sd_, sd_**2, sd_**3, sdd[:, None], sddd[:, None]))
        return self._law_cache[1]

    def _score_many(self, us, solved, qs, results):
        """Build, sample, cost and check the solved candidates; fill ``results``."""
        law, robot, names = self.motion_law, self.robot, self.robot.joint_names
        paths = build_paths(robot, qs, law.duration, self.sample_rate_hz, self.resolution)
        t, s, sd, sd2, sd3, sdd, sddd = self._law_grid(law)
        Q0, Q1, Q2, Q3 = paths.derivatives(s)
        # JointTrajectory.evaluate's chain rule, term for term.
        q, qd, qdd = Q0, Q1 * sd, Q2 * sd2 + Q1 * sdd
        qddd = Q3 * sd3 + 3.0 * Q2 * sd * sdd + Q1 * sddd
        batched = BATCHED.get(self.cost)
        costs = batched(q, qd, qdd, qddd) if batched is not None else None
        within = within_limits_many(q, qd, qdd, robot)
        for j, k in enumerate(solved):
            if paths.errors[j] is not None:
                results[k] = paths.errors[j]
                continue
            samples = Samples(t, q[j], qd[j], qdd[j], qddd[j], names)
            cost = float(costs[j]) if costs is not None else self.cost(samples)
            feasibility = Feasibility([]) if within[j] else check_limits(samples, robot)
            trajectory = paths.trajectory(j, law, names)
            results[k] = self._with_clearance(
                Evaluation(us[k], qs[j], trajectory, samples, cost, feasibility)
            )
            self.evaluations += 1

    def evaluate_motion_law(self, motion_law, base):
        """The base path under another motion law of the same duration (no IK)."""
        return self._score(base.u, base.q, base.trajectory.with_motion_law(motion_law))

    def _score(self, u, q, trajectory):
        samples = trajectory.sample(self.sample_rate_hz)
        self.evaluations += 1
        return self._with_clearance(
            Evaluation(
                u, q, trajectory, samples, self.cost(samples), check_limits(samples, self.robot)
            )
        )

    def _with_clearance(self, evaluation):
        """The evaluation with its clearance check (collisions join its violations)."""
        if self.clearance is None:
            return evaluation
        excess, violations = self.clearance.search_check(evaluation.samples)
        evaluation.clearance = excess
        if violations:
            evaluation.feasibility = Feasibility(evaluation.feasibility.violations + violations)
        return evaluation

    def initial(self):
        """The nominal path: every volume at u = 0, IK chained from ``q_seed``."""
        return self.evaluate(self.nominal_parameters())
