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


def pair_margins(self_pair, min_distance, self_margin):
    """The margin of each pair (m): ``self_margin`` where the robot meets itself,
    ``min_distance`` where it meets an obstacle. The one rule every check, file and page
    applies (``clearance.min_distance`` and ``clearance.self_min_distance``)."""
    return np.where(np.asarray(self_pair, bool), float(self_margin), float(min_distance))


@dataclass
class Clearance:
    """Clearance along a sampled trajectory (m).

    ``distance[k]`` is the signed distance at sample k (negative: penetration) of the
    pair ``pairs[k]`` that comes nearest its own margin (``self_pair[k]``: the robot with
    itself, margin ``self_margin``; else an obstacle, margin ``min_distance``).
    ``bound_excess`` is the interval lower bound of the module docstring less each pair's
    margin, for the gaps between samples (≥ 0 keeps every margin); ``bound`` that as a
    distance, against the worst sample's margin.
    """

    t: np.ndarray
    distance: np.ndarray
    pairs: list
    bound: float
    min_distance: float  #: the obstacle margin asked for
    self_pair: np.ndarray = None  #: per sample: is the closest pair the robot with itself
    self_margin: float = None  #: the margin of the robot against itself (None: unchecked)
    bound_excess: float = None  #: the bound less the pairs' margins (None: bound − margin)

    @property
    def margins(self):
        """(N,) the margin of each sample's pair."""
        self_pair = np.zeros(len(self.distance), bool) if self.self_pair is None else self.self_pair
        return pair_margins(self_pair, self.min_distance, self.self_margin or 0.0)

    @property
    def excess(self):
        """(N,) each sample's distance less its pair's margin (≥ 0 keeps it)."""
        return self.distance - self.margins

    @property
    def worst(self):
        """The sample nearest its margin (the one a report names)."""
        return int(np.argmin(self.excess))

    @property
    def margin(self):
        """The margin of the worst sample's pair (m)."""
        return float(self.margins[self.worst])

    @property
    def is_self_pair(self):
        return bool(self.self_pair is not None and self.self_pair[self.worst])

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
            "min_distance_m": self.margin,  # the margin of clearance_pair
            "clearance_margins_m": {
                "obstacles": float(self.min_distance),
                "self": None if self.self_margin is None else float(self.self_margin),
            },
        }


def _is_robot(plant, inspector, moving, gid):
    return int(plant.GetBodyFromFrameId(inspector.GetFrameId(gid)).index()) in moving


def scene_graph_clearance(
    robot, Q, t, min_distance, self_collision=True, horizon=1.0, self_margin=0.0
):
    """Drake's own clearance on every configuration of Q (N, nq) at times t (N,).

    Every pair the scene graph does not filter, robot against obstacle (and against
    itself with ``self_collision``), within its margin + ``horizon``; per sample the pair
    nearest its own margin (:func:`pair_margins`) is kept. A sample with no pair that
    close reports the obstacle margin + ``horizon`` (it is at least that far).
    Returns ``(distance (N,), pairs, self_pair (N,))``.
    """
    plant, scene_graph = robot.plant, robot.scene_graph
    sg_context = scene_graph.GetMyContextFromRoot(robot.diagram_context)
    port = scene_graph.get_query_output_port()
    inspector = scene_graph.model_inspector()
    moving = SphereModel._moving_bodies(plant, robot)
    reach = max(min_distance, self_margin if self_collision else 0.0) + horizon
    distance, pairs = np.full(len(Q), min_distance + horizon), [("", "")] * len(Q)
    excess = np.full(len(Q), horizon)
    self_pair = np.zeros(len(Q), bool)
    for k, q in enumerate(np.atleast_2d(Q)):
        plant.SetPositions(robot.context, q)
        query = port.Eval(sg_context)
        for result in query.ComputeSignedDistancePairwiseClosestPoints(reach):
            a = _is_robot(plant, inspector, moving, result.id_A)
            b = _is_robot(plant, inspector, moving, result.id_B)
            if not (a or b) or (a and b and not self_collision):
                continue
            margin = self_margin if (a and b) else min_distance
            if result.distance - margin < excess[k]:
                excess[k] = result.distance - margin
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
        robot, Q, t, model.min_distance, model.self_collision, 0.1, model.self_margin
    )
    # Between samples: the search's own interval bound, sphere by sphere, on every sample
    # (the spheres' distances are Drake's, to 1e-15 m; tested). Reported as a distance to
    # the obstacles: the excess over the margin plus the margin. Its chord deviation δ
    # comes from second differences, which need a uniform grid: with the via times in
    # it, a short interval next to a full one reads as an acceleration and lowered the
    # patient case's bound by 0.23 mm (below its margin) for nothing.
    grid_Q = Q if grid_Q is None else grid_Q
    clearance = Clearance(
        np.asarray(t, float), distance, pairs, 0.0, model.min_distance, self_pair,
        model.self_margin if model.self_collision else None,
    )  # fmt: skip
    if len(grid_Q) > 1:
        clearance.bound_excess = float(
            np.min(model.interval_bounds_compiled(grid_Q, threshold=np.inf))
        )
    else:
        clearance.bound_excess = float(clearance.excess.min())
    clearance.bound = clearance.bound_excess + clearance.margin
    return clearance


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
            # The search's bound does not say which pair it is; the violation gives the
            # shortfall below that pair's own margin (value − limit), limit 0.
            edges = np.flatnonzero(np.diff(np.concatenate([[0], bad.astype(np.int8), [0]])))
            for start, stop in zip(edges[0::2], edges[1::2]):
                worst = start + int(np.argmin(excess[start:stop]))
                violations.append(
                    Violation(
                        "collision", "", float(samples.t[index[worst]]), float(excess[worst]), 0.0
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
    margin = clearance.margins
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
    if not out and clearance.bound_excess < -TOL_M:
        k = clearance.worst
        out.append(
            Violation(
                "collision",
                clearance.pairs[k][0],
                float(clearance.t[k]),
                float(clearance.bound),
                clearance.margin,
                tuple(clearance.pairs[k]),
            )
        )
    return out


def clearance_on_grid(scenario, t, q):
    """Drake's clearance of a scenario's robot along configurations ``q`` (N, nq) at times
    ``t``, for :mod:`drakerelax.testing`: ``(distance_m, "a – b", time_s, margin_m,
    self_pair)`` of the sample nearest its pair's margin."""
    spec = scenario.clearance
    self_collision = bool(getattr(spec, "self_collision", True))
    margin = float(getattr(spec, "min_distance", 0.0))
    self_margin = float(getattr(spec, "self_min_distance", 0.0))
    t = np.asarray(t, float)
    distance, pairs, self_pair = scene_graph_clearance(
        scenario.robot, np.atleast_2d(q), t, margin, self_collision, 0.1, self_margin
    )
    clearance = Clearance(
        t, distance, pairs, 0.0, margin, self_pair, self_margin if self_collision else None
    )
    k = clearance.worst
    return (
        float(distance[k]),
        " – ".join(pairs[k]),
        float(t[k]),
        clearance.margin,
        bool(self_pair[k]),
    )
