"""Evaluation of a candidate path: volume parameters u → IK → trajectory → cost, limits.

The optimiser changes one via-point at a time, so an evaluation re-solves only the IK
of the via-points whose parameters differ from a base evaluation (warm-started from the
base's solution there, which keeps the IK branch), and reuses the rest. After IK the
path is built and sampled by the builder's compiled loops (trajectory/kernels.py,
robot/chain_kernel.py); :meth:`Evaluator.evaluate_many` takes many candidates through
them at once as stacked arrays, and the limit test and the max costs are read off the
per-joint extrema the sampling returns.
"""

from dataclasses import dataclass

import numpy as np

from drakerelax.check.clearance import ClearanceCheck
from drakerelax.check.limits import Feasibility, check_limits, within_limits_many
from drakerelax.errors import DrakeRelaxError
from drakerelax.evaluation.costs import BATCHED, LARGEST_OF
from drakerelax.robot.ik import solve_via_point
from drakerelax.trajectory.builder import (
    Samples,
    build_paths,
    build_trajectory,
    law_values,
    sample_times,
)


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
        #: Analytic Jacobians taken (search.linear_model.analytic_model).
        self.jacobians = 0
        self._law_cache = None  # (law, its values on the cost grid)
        #: Candidates per stacked pass of :meth:`evaluate_many`: 4 keep a pass's arrays
        #: (≈ 1 MB per candidate) in the cache and off fresh pages; 16 made minimax's
        #: case-A Jacobian 1.2x slower (benchmarks/bench_pipeline.py).
        self.chunk = 4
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
        if base is None:
            q = []
            for index, (volume, u_i) in enumerate(zip(self.volumes, u)):
                warm_start = q[-1] if q else self.q_seed
                q.append(solve_via_point(self.robot, volume, u_i, warm_start, index))
                self.ik_solves += 1
            return np.array(q)
        q = np.array(base.q)
        for index in _changed(u, base.u):
            q[index] = solve_via_point(self.robot, self.volumes[index], u[index], q[index], index)
            self.ik_solves += 1
        return q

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
        joints), a chunk of candidates at a time, with no Python loop over samples.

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
        # In chunks: one candidate's arrays are ~1 MB, and a whole batch's spill out of
        # the caches (benchmarks/bench_pipeline.py measures the chunk sizes).
        for first in range(0, len(solved), self.chunk):
            chunk = slice(first, first + self.chunk)
            self._score_many(us, solved[chunk], qs[chunk], results)
        if not return_exceptions:
            for result in results:
                if isinstance(result, DrakeRelaxError):
                    raise result
        return results

    def law_grid(self, law):
        """t and the law's values on the cost grid (builder.law_values); cached per law
        (the evaluation and the exact Jacobian at the same path both read them)."""
        if self._law_cache is None or self._law_cache[0] is not law:
            t = sample_times(law.duration, self.sample_rate_hz)
            self._law_cache = (law, t, law_values(law, t))
        return self._law_cache[1:]

    def _score_many(self, us, solved, qs, results):
        """Build, sample, cost and check the solved candidates; fill ``results``."""
        law, robot, names = self.motion_law, self.robot, self.robot.joint_names
        paths = build_paths(robot, qs, law.duration, self.sample_rate_hz, self.resolution)
        t, values = self.law_grid(law)
        (q, qd, qdd, qddd), extrema = paths.sample(values)
        batched, order = BATCHED.get(self.cost), LARGEST_OF.get(self.cost)
        if order is not None:  # max |x| over samples and joints = max(|min|, |max|) per joint
            costs = np.max(np.abs(extrema[:, order]), axis=(1, 2))
        else:
            costs = batched(q, qd, qdd, qddd) if batched is not None else None
        within = within_limits_many(extrema, robot)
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


def _changed(u, u_base):
    """Indices of the volumes whose parameters differ between ``u`` and ``u_base``.

    One comparison of the concatenated parameters instead of one ``array_equal`` per
    volume (21 of those cost 0.08 ms, a tenth of a case-A evaluation). A nan differs
    from everything, itself included, as in ``array_equal``."""
    sizes = [b.size for b in u_base]
    try:
        differs = np.concatenate(u) != np.concatenate(u_base)
    except ValueError:  # not all 1-D
        differs = None
    if differs is None or [a.size for a in u] != sizes:
        return [i for i, (a, b) in enumerate(zip(u, u_base)) if not np.array_equal(a, b)]
    if not differs.any():
        return []
    starts = np.cumsum([0] + sizes[:-1])
    nonempty = np.flatnonzero(sizes)
    changed = np.logical_or.reduceat(differs, starts[nonempty])
    return nonempty[changed].tolist()
