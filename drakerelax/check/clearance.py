"""Collision clearance: the robot's distance to the obstacles (and to itself) over a
trajectory, conservative between samples.

Two computations of the same distances:

* :class:`SphereModel`, for the search: the robot's collision geometry as spheres
  (exact for the bundled robots, whose collision geometry *is* spheres; for any other
  shape a cover that reaches at most ``robot.sphere_tolerance`` beyond it, which only
  errs on the safe side; :mod:`drakerelax.check.sphere_cover`), the obstacles as
  boxes, cylinders and spheres, and sphere-to-obstacle signed distances in numpy over
  all sampled configurations at once (sphere: |c − o| − r − ρ; box and cylinder: the
  point's signed distance to the solid minus ρ). Collision filters are read from Drake's
  scene graph, so the pairs are Drake's.
* :func:`scene_graph_clearance`, for the final result: Drake's own signed distances
  (``QueryObject.ComputeSignedDistancePairwiseClosestPoints``) on every sample.

Between samples. The distance of a sphere to an obstacle is 1-Lipschitz in the sphere's
centre. Over one sample interval the centre moves from c_k to c_{k+1} along a curve
that stays within δ = a·Δt²/8 of the chord (a bounds the centre's acceleration), so every
point of it lies within |c_{k+1} − c_k|/2 + δ of one end, and

    d(t) ≥ min(d_k, d_{k+1}) − |c_{k+1} − c_k| / 2 − δ     for t_k ≤ t ≤ t_{k+1}.

The search therefore checks this interval bound on a subsample (``SEARCH_RATE_HZ``): a
coarser subsample makes the check more conservative, never blind to a crossing. At
25 Hz, a point moving at 0.4 m/s (the C-arm's fastest parts on the case study) costs
8 mm of the margin. δ is taken from the second differences of the centres on the
subsample, doubled (1 mm at 25 Hz and 5 m/s²).
"""

from dataclasses import dataclass

import numpy as np

from drakerelax.check.limits import Violation
from drakerelax.check.spheres import SphereModel, _short_name
from drakerelax.trajectory.builder import sample_times

#: A clearance within this of its margin keeps it (m): DESIGN.md's numerical tolerance,
#: far above the round-off of the bound's estimate δ between grids.
TOL_M = 1e-5
#: The search checks clearance at this rate (Hz); see the module docstring.
SEARCH_RATE_HZ = 25.0


@dataclass
class Clearance:
    """Clearance along a sampled trajectory (m).

    ``distance[k]`` is the smallest signed distance at sample k (negative: penetration),
    ``pair[k]`` the two geometries it is between; ``bound`` the interval lower bound of
    the module docstring, for the gaps between samples.
    """

    t: np.ndarray
    distance: np.ndarray
    pairs: list
    bound: float
    min_distance: float  #: the margin asked for
    self_pair: np.ndarray = None  #: per sample: is the closest pair the robot with itself

    @property
    def worst(self):
        return int(np.argmin(self.distance))

    @property
    def min_clearance_m(self):
        return float(self.distance[self.worst])

    @property
    def pair(self):
        return self.pairs[self.worst]

    @property
    def time_s(self):
        return float(self.t[self.worst])

    def as_dict(self):
        return {
            "min_clearance_m": self.min_clearance_m,
            "clearance_pair": list(self.pair),
            "clearance_time_s": self.time_s,
            "clearance_bound_m": float(self.bound),
            "min_distance_m": float(self.min_distance),
        }


def _is_robot(plant, inspector, moving, gid):
    return int(plant.GetBodyFromFrameId(inspector.GetFrameId(gid)).index()) in moving


def scene_graph_clearance(robot, Q, t, min_distance, self_collision=True, horizon=1.0):
    """Drake's own clearance on every configuration of Q (N, nq) at times t (N,).

    Every pair the scene graph does not filter, robot against obstacle (and against
    itself with ``self_collision``), within ``min_distance + horizon``; a sample with no
    pair that close reports that distance (it is at least that far).
    """
    plant, scene_graph = robot.plant, robot.scene_graph
    sg_context = scene_graph.GetMyContextFromRoot(robot.diagram_context)
    port = scene_graph.get_query_output_port()
    inspector = scene_graph.model_inspector()
    moving = SphereModel._moving_bodies(plant, robot)
    reach = min_distance + horizon
    distance, pairs = np.full(len(Q), reach), [("", "")] * len(Q)
    self_pair = np.zeros(len(Q), bool)
    for k, q in enumerate(np.atleast_2d(Q)):
        plant.SetPositions(robot.context, q)
        query = port.Eval(sg_context)
        for result in query.ComputeSignedDistancePairwiseClosestPoints(reach):
            a = _is_robot(plant, inspector, moving, result.id_A)
            b = _is_robot(plant, inspector, moving, result.id_B)
            if not (a or b) or (a and b and not self_collision):
                continue
            if result.distance < distance[k]:
                distance[k] = result.distance
                names = (
                    _short_name(inspector.GetName(result.id_A)),
                    _short_name(inspector.GetName(result.id_B)),
                )
                pairs[k] = names if a else names[::-1]
                self_pair[k] = a and b
    return distance, pairs, self_pair


def trajectory_clearance(robot, model, t, Q, grid_Q=None):
    """The final check of a sampled trajectory: Drake's distances on every configuration
    of Q (at times t), and the bound between samples from the motion of the robot's
    spheres (``model``) on ``grid_Q``, the samples of a uniform time grid (default Q,
    when t is one)."""
    distance, pairs, self_pair = scene_graph_clearance(
        robot, Q, t, model.min_distance, model.self_collision, horizon=0.1
    )
    # Between samples: the search's own interval bound, sphere by sphere, on every sample
    # (the spheres' distances are Drake's, to 1e-15 m; tested). Reported as a distance to
    # the obstacles: the excess over the margin plus the margin. Its chord deviation δ
    # comes from second differences, which need a uniform grid: with the via times in
    # it, a short interval next to a full one reads as an acceleration and lowered the
    # patient case's bound by 0.23 mm (below its margin) for nothing.
    grid_Q = Q if grid_Q is None else grid_Q
    if len(grid_Q) > 1:
        excess = float(np.min(model.interval_bounds_compiled(grid_Q, threshold=np.inf)))
        bound = excess + model.min_distance
    else:
        bound = float(distance.min())
    return Clearance(np.asarray(t, float), distance, pairs, bound, model.min_distance, self_pair)


class ClearanceCheck:
    """A scenario's clearance check: its sphere model, margins and search subsample.

    Parameters
    ----------
    robot : Robot
        With its obstacles.
    spec : ClearanceSpec
        ``min_distance`` (m, to the obstacles), ``self_collision``, ``self_min_distance``.
    sample_rate_hz : float
        The trajectory's sample rate; the search checks every ``stride``-th sample
        (``SEARCH_RATE_HZ``), the final check every sample.
    """

    def __init__(self, robot, spec, sample_rate_hz, search_rate_hz=SEARCH_RATE_HZ):
        self.robot = robot
        self.min_distance = float(spec.min_distance)
        self.self_margin = float(getattr(spec, "self_min_distance", 0.0))
        self.model = SphereModel(robot, self.min_distance, spec.self_collision, self.self_margin)
        self.stride = max(1, int(round(sample_rate_hz / search_rate_hz)))

    def subsample(self, n):
        """Indices of the search's subsample of n samples (both ends included)."""
        index = np.arange(0, n, self.stride)
        return index if index[-1] == n - 1 else np.append(index, n - 1)

    def search_check(self, samples):
        """(excess (K − 1,), collision violations) on the subsample of ``samples``: the
        interval lower bounds less the margins, and one violation per run below 0."""
        index = self.subsample(len(samples.t))
        excess = self.model.interval_bounds_compiled(samples.q[index])
        violations = []
        bad = excess < 0.0
        if bad.any():
            edges = np.flatnonzero(np.diff(np.concatenate([[0], bad.astype(np.int8), [0]])))
            for start, stop in zip(edges[0::2], edges[1::2]):
                worst = start + int(np.argmin(excess[start:stop]))
                violations.append(
                    Violation(
                        "collision",
                        "",
                        float(samples.t[index[worst]]),
                        float(excess[worst] + self.min_distance),
                        self.min_distance,
                    )
                )
        return excess, violations

    def final_check(self, trajectory, sample_rate_hz, via_times=()):
        """The result's check: Drake's distances on every sample and at the via-points,
        conservative between samples; a :class:`Clearance` and its violations."""
        grid = sample_times(trajectory.duration, sample_rate_hz)
        t = np.union1d(grid, np.asarray(via_times))
        Q = trajectory.positions(t)
        grid_Q = Q[np.searchsorted(t, grid)]  # t holds every grid time exactly
        clearance = trajectory_clearance(self.robot, self.model, t, Q, grid_Q=grid_Q)
        return clearance, clearance_violations(clearance, self.self_margin)


def clearance_violations(clearance, self_margin=0.0):
    """One collision violation per run of samples below the margin (the pair named),
    and one when every sample keeps it but the bound between samples does not."""
    margin = np.where(clearance.self_pair, self_margin, clearance.min_distance)
    bad = clearance.distance < margin - TOL_M
    out = []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], bad.astype(np.int8), [0]])))
    for start, stop in zip(edges[0::2], edges[1::2]):
        k = start + int(np.argmin(clearance.distance[start:stop]))
        pair = tuple(clearance.pairs[k])
        out.append(
            Violation(
                "collision",
                pair[0],
                float(clearance.t[k]),
                float(clearance.distance[k]),
                float(margin[k]),
                pair,
            )
        )
    # The bound is the excess over each pair's own margin, plus the obstacle margin.
    if not out and clearance.bound < clearance.min_distance - TOL_M:
        k = clearance.worst
        out.append(
            Violation(
                "collision",
                clearance.pairs[k][0],
                float(clearance.t[k]),
                float(clearance.bound),
                float(clearance.min_distance),
                tuple(clearance.pairs[k]),
            )
        )
    return out


def clearance_on_grid(scenario, t, q):
    """Drake's clearance of a scenario's robot along configurations ``q`` (N, nq) at times
    ``t``, for :mod:`drakerelax.testing`: ``(min_distance_m, "a – b", time_s)``."""
    spec = scenario.clearance
    self_collision = bool(getattr(spec, "self_collision", True))
    margin = float(getattr(spec, "min_distance", 0.0))
    distance, pairs, _ = scene_graph_clearance(
        scenario.robot, np.atleast_2d(q), np.asarray(t, float), margin, self_collision, 0.1
    )
    k = int(np.argmin(distance))
    return float(distance[k]), " – ".join(pairs[k]), float(np.asarray(t)[k])
