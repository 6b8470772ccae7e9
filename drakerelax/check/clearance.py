"""Collision clearance: the robot's distance to the obstacles (and to itself) over a
trajectory, conservative between samples.

Two computations of the same distances:

* :class:`SphereModel`, for the search: the robot's collision geometry as spheres
  (exact for the bundled robots, whose collision geometry *is* spheres; a bounding
  sphere for any other primitive, which only errs on the safe side), the obstacles as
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
from pydrake.geometry import Box, Capsule, Cylinder, Ellipsoid, Role, Sphere
from pydrake.multibody.tree import BodyIndex

from drakerelax.check.limits import Violation
from drakerelax.errors import ModelError
from drakerelax.robot.chain import chain_poses, serial_chain
from drakerelax.robot.obstacles import NAME_PREFIX
from drakerelax.trajectory.builder import sample_times

#: A clearance within this of its margin keeps it (m): DESIGN.md's numerical tolerance,
#: far above the round-off of the bound's estimate δ between grids.
TOL_M = 1e-5
#: The search checks clearance at this rate (Hz); see the module docstring.
SEARCH_RATE_HZ = 25.0


def _short_name(name):
    """A geometry's name without Drake's model-instance scope (``ur5e::x`` → ``x``)."""
    name = name.split("::", 1)[1] if "::" in name else name
    return name[len(NAME_PREFIX) :] if name.startswith(NAME_PREFIX) else name


def _bounding_radius(shape):
    if isinstance(shape, Sphere):
        return shape.radius()
    if isinstance(shape, Box):
        return 0.5 * float(np.linalg.norm([shape.width(), shape.depth(), shape.height()]))
    if isinstance(shape, Cylinder):
        return float(np.hypot(shape.radius(), 0.5 * shape.length()))
    if isinstance(shape, Capsule):
        return shape.radius() + 0.5 * shape.length()
    if isinstance(shape, Ellipsoid):
        return max(shape.a(), shape.b(), shape.c())
    return None


def _signed_distance(kind, size, p):
    """Signed distance of points p (..., 3), in the obstacle's frame, to the solid."""
    if kind == "sphere":
        return np.linalg.norm(p, axis=-1) - size[0]
    if kind == "box":
        q = np.abs(p) - size
    else:  # cylinder: radius size[0], half-length size[1], about z
        q = np.stack(
            [np.linalg.norm(p[..., :2], axis=-1) - size[0], np.abs(p[..., 2]) - size[1]], axis=-1
        )
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    return outside + np.minimum(np.max(q, axis=-1), 0.0)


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

    @property
    def ok(self):
        return self.bound >= self.min_distance

    def as_dict(self):
        return {
            "min_clearance_m": self.min_clearance_m,
            "clearance_pair": list(self.pair),
            "clearance_time_s": self.time_s,
            "clearance_bound_m": float(self.bound),
            "min_distance_m": float(self.min_distance),
        }


def _cluster(indices, centres, radii, reach):
    """Greedy ball cover of one body's spheres: each cluster takes the first sphere left
    and every other one left that lies within ``reach`` of it (centre distance plus
    radius), so each cluster's bounding sphere stays small."""
    left, clusters = list(indices), []
    while left:
        seed = centres[left[0]]
        members = [i for i in left if np.linalg.norm(centres[i] - seed) + radii[i] <= reach]
        members = members or [left[0]]
        clusters.append(np.array(members, int))
        left = [i for i in left if i not in members]
    return clusters


def _slack(centres):
    """|c_{k+1} − c_k| / 2 + δ of each moving centre over each interval: centres (3, N, M)
    → (N − 1, M); δ = a Δt²/8 from the largest second difference, doubled (see the
    module docstring)."""
    step = np.sqrt(sum(np.diff(c, axis=0) ** 2 for c in centres))
    slack = 0.5 * step
    if centres.shape[1] > 2:
        bend = np.sqrt(sum(np.diff(c, 2, axis=0) ** 2 for c in centres))
        slack = slack + 2.0 * np.max(bend, axis=0) / 8.0
    return slack


class SphereModel:
    """The search's clearance model of a robot and its obstacles (see the module
    docstring).

    Spheres are grouped in clusters of nearby ones on one body, each with a bounding
    sphere: a cluster whose bounding sphere keeps clear of an obstacle (or of another
    cluster) by more than a threshold over the whole trajectory needs no sphere-level
    distances, which keeps the search's check cheap.

    Parameters
    ----------
    robot : Robot
    min_distance : float
        The margin (m) between any robot geometry and any obstacle.
    self_collision : bool
        Also the robot against itself (pairs filtered in the scene graph excluded).
    self_margin : float
        The margin (m) of the robot against itself (0: its geometry must not touch).
    """

    #: A cluster holds the spheres within this distance of its first one (m).
    CLUSTER_REACH = 0.45

    def __init__(self, robot, min_distance, self_collision=True, self_margin=0.0):
        self.robot, self.min_distance = robot, float(min_distance)
        self.self_collision, self.self_margin = bool(self_collision), float(self_margin)
        plant, inspector = robot.plant, robot.scene_graph.model_inspector()
        moving = self._moving_bodies(plant, robot)
        spheres, obstacles = [], []
        context = plant.CreateDefaultContext()
        for gid in inspector.GetAllGeometryIds(Role.kProximity):
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
            shape, X_BG = inspector.GetShape(gid), inspector.GetPoseInFrame(gid)
            if int(body.index()) not in moving:
                X_WG = plant.EvalBodyPoseInWorld(context, body).multiply(X_BG)
                obstacles.append(self._obstacle(shape, X_WG, gid, inspector))
                continue
            radius = _bounding_radius(shape)
            if radius is None:
                raise ModelError(
                    f"robot.model: collision geometry '{inspector.GetName(gid)}' "
                    f"is a {type(shape).__name__}; the clearance check supports "
                    "primitive shapes"
                )
            spheres.append((int(body.index()), X_BG.translation(), radius, gid))
        self.obstacles = obstacles
        self.bodies = sorted({b for b, _, _, _ in spheres})
        self._chains = self._relative_chains(plant)
        body_of = np.array([self.bodies.index(b) for b, _, _, _ in spheres], int)
        centre_B = np.array([c for _, c, _, _ in spheres], float).reshape(-1, 3)
        self.radii = np.array([r for _, _, r, _ in spheres], float)
        ids = [g for *_, g in spheres]
        self.sphere_names = [_short_name(inspector.GetName(g)) for g in ids]
        self._body_of, self._centre_B = body_of, centre_B
        # Clusters, per body, with bounding spheres in the body frame.
        clusters = []
        for k in range(len(self.bodies)):
            clusters += _cluster(
                np.flatnonzero(body_of == k), centre_B, self.radii, self.CLUSTER_REACH
            )
        self._clusters = clusters
        self._cluster_body = np.array([body_of[c[0]] for c in clusters], int)
        self._cluster_centre = np.array([centre_B[c].mean(axis=0) for c in clusters])
        self._cluster_radius = np.array(
            [
                np.max(np.linalg.norm(centre_B[c] - m, axis=1) + self.radii[c])
                for c, m in zip(clusters, self._cluster_centre)
            ]
        )
        # What Drake would check: pairs not filtered in the scene graph.
        self._checked = np.array(
            [[not inspector.CollisionFiltered(g, o[3]) for o in obstacles] for g in ids], bool
        ).reshape(len(ids), len(obstacles))
        self._cluster_pairs = {}  # (cluster a, cluster b) -> sphere pairs (P, 2)
        if self.self_collision:
            for a in range(len(clusters)):
                for b in range(a + 1, len(clusters)):
                    pairs = [
                        (i, j)
                        for i in clusters[a]
                        for j in clusters[b]
                        if not inspector.CollisionFiltered(ids[i], ids[j])
                    ]
                    if pairs:
                        self._cluster_pairs[(a, b)] = np.array(pairs, int)

    @staticmethod
    def _moving_bodies(plant, robot):
        """Indices of the bodies whose pose depends on q, and of the base body: the
        robot. Other bodies are welded to the world (the model's own fixed obstacles)."""
        context = plant.CreateDefaultContext()
        bodies = [plant.get_body(BodyIndex(i)) for i in range(plant.num_bodies())]
        poses = [plant.EvalBodyPoseInWorld(context, b).GetAsMatrix4() for b in bodies]
        plant.SetPositions(context, plant.GetPositions(context) + 0.1)
        moving = {
            i
            for i, b in enumerate(bodies)
            if not np.allclose(poses[i], plant.EvalBodyPoseInWorld(context, b).GetAsMatrix4())
        }
        base = plant.GetFrameByName(robot.base_frame_name).body()
        return moving | {int(base.index())}

    @staticmethod
    def _obstacle(shape, X_WG, gid, inspector):
        name = _short_name(inspector.GetName(gid))
        if isinstance(shape, Sphere):
            size = np.array([shape.radius()])
            kind = "sphere"
        elif isinstance(shape, Box):
            size = 0.5 * np.array([shape.width(), shape.depth(), shape.height()])
            kind = "box"
        elif isinstance(shape, Cylinder):
            size = np.array([shape.radius(), 0.5 * shape.length()])
            kind = "cylinder"
        else:
            raise ModelError(
                f"obstacle '{name}' is a {type(shape).__name__}; the clearance "
                "check supports box, cylinder and sphere obstacles"
            )
        return (kind, X_WG, size, gid, name)

    # -- geometry ---------------------------------------------------------------------
    def _relative_chains(self, plant):
        """For each body (shallowest first): the nearest ancestor among the bodies (or
        -1, the world) and the chain from it, so that all poses take one pass."""
        world = int(plant.world_body().index())
        joints = {
            int(plant.get_joint(j).child_body().index()): plant.get_joint(j)
            for j in plant.GetJointIndices()
        }
        ancestors = {}
        for b in self.bodies:
            chain_bodies, body = [], plant.get_body(BodyIndex(b))
            while int(body.index()) != world and int(body.index()) in joints:
                body = joints[int(body.index())].parent_body()
                chain_bodies.append(int(body.index()))
            ancestors[b] = chain_bodies
        self.bodies = sorted(self.bodies, key=lambda b: len(ancestors[b]))  # shallowest first
        chains = []
        for b in self.bodies:
            parent = next((a for a in ancestors[b] if a in self.bodies), None)
            start = plant.get_body(BodyIndex(parent)) if parent is not None else None
            chain = serial_chain(plant, plant.get_body(BodyIndex(b)).body_frame(), start)
            if chain is None:
                raise ModelError("robot.model: the clearance check needs a serial chain")
            chains.append((self.bodies.index(parent) if parent is not None else -1, chain))
        return chains

    def _body_poses(self, Q):
        """Poses R (B, N, 3, 3), p (B, N, 3) of the bodies, each from its ancestor's."""
        Q = np.atleast_2d(np.asarray(Q, float))
        R = np.empty((len(self.bodies), Q.shape[0], 3, 3))
        p = np.empty((len(self.bodies), Q.shape[0], 3))
        for k, (parent, chain) in enumerate(self._chains):
            R_rel, p_rel = chain_poses(chain, Q)
            if parent < 0:
                R[k], p[k] = R_rel, p_rel
            else:
                R[k] = np.matmul(R[parent], R_rel)
                p[k] = p[parent] + np.einsum("nij,nj->ni", R[parent], p_rel)
        return R, p

    @staticmethod
    def _place(R, p, body, local):
        """World positions (3, N, M) of points ``local`` (M, 3) on bodies ``body`` (M,)."""
        world = np.einsum("mnij,mj->mni", R[body], local) + p[body]
        return np.transpose(world, (2, 1, 0))

    def centres(self, Q):
        """Sphere centres in the world, shape (N, S, 3), for configurations Q (N, nq)."""
        R, p = self._body_poses(Q)
        return np.moveaxis(self._place(R, p, self._body_of, self._centre_B), 0, 2)

    def _obstacle_distance(self, o, x, y, z):
        """Signed distance of points (x, y, z) (each (N, M)) to obstacle ``o``'s solid."""
        kind, X_WO, size, _, _ = self.obstacles[o]
        R, t = X_WO.rotation().matrix(), X_WO.translation()
        dx, dy, dz = x - t[0], y - t[1], z - t[2]
        lx = R[0, 0] * dx + R[1, 0] * dy + R[2, 0] * dz
        ly = R[0, 1] * dx + R[1, 1] * dy + R[2, 1] * dz
        lz = R[0, 2] * dx + R[1, 2] * dy + R[2, 2] * dz
        if kind == "sphere":
            return np.sqrt(lx * lx + ly * ly + lz * lz) - size[0]
        if kind == "box":
            q = (np.abs(lx) - size[0], np.abs(ly) - size[1], np.abs(lz) - size[2])
        else:
            q = (np.sqrt(lx * lx + ly * ly) - size[0], np.abs(lz) - size[1])
        outside = np.sqrt(sum(np.maximum(c, 0.0) ** 2 for c in q))
        return outside + np.minimum(np.maximum.reduce(q), 0.0)

    # -- the checks -----------------------------------------------------------------------
    def interval_bounds(self, Q, threshold=0.01):
        """The conservative lower bound of the clearance over each interval between
        consecutive configurations of Q (N, nq), less its margin (``min_distance`` against
        obstacles, ``self_margin`` against the robot itself): shape (N − 1,); ≥ 0 keeps
        the margins.

        Where a cluster's bounding sphere keeps ``threshold`` clear over an interval, its
        bound stands (a lower bound too); elsewhere the spheres' own bound is computed,
        on those intervals only."""
        R, p = self._body_poses(Q)
        n = R.shape[1]
        bound = np.full(max(n - 1, 0), np.inf)
        if n < 2:
            return bound
        cc = self._place(R, p, self._cluster_body, self._cluster_centre)  # (3, N, C)
        c_slack = _slack(cc)  # (N − 1, C)
        spheres = []  # placed on first need: (centres (3, N, S), slack (N − 1, S))

        def sphere_data():
            if not spheres:
                sc = self._place(R, p, self._body_of, self._centre_B)
                spheres.extend([sc, _slack(sc)])
            return spheres

        def refine(near, lower_of):
            """Fold in the sphere-level bounds of the near (interval, item) cells."""
            for col in np.flatnonzero(near.any(axis=0)):
                intervals = np.flatnonzero(near[:, col])
                low = lower_of(col, intervals)
                bound[intervals] = np.minimum(bound[intervals], low)

        for o in range(len(self.obstacles)):
            cols = [k for k, c in enumerate(self._clusters) if self._checked[c, o].any()]
            if not cols:
                continue
            d = self._obstacle_distance(o, *cc[:, :, cols]) - self._cluster_radius[cols]
            lower = np.minimum(d[:-1], d[1:]) - c_slack[:, cols] - self.min_distance
            near = lower < threshold
            np.minimum(bound, np.where(near, np.inf, lower).min(axis=1), out=bound)

            def obstacle_lower(col, intervals, o=o, cols=cols):
                members = self._clusters[cols[col]]
                members = members[self._checked[members, o]]
                sc, slack = sphere_data()
                at = np.union1d(intervals, intervals + 1)
                d = self._obstacle_distance(o, *sc[:, at][:, :, members]) - self.radii[members]
                row = np.searchsorted(at, intervals)
                lo = np.minimum(d[row], d[row + 1]) - slack[intervals][:, members]
                return np.min(lo, axis=1) - self.min_distance

            refine(near, obstacle_lower)
        if self._cluster_pairs:
            keys = list(self._cluster_pairs)
            a, b = np.array(keys).T
            gap = np.sqrt(sum((cc[k][:, a] - cc[k][:, b]) ** 2 for k in range(3)))
            d = gap - self._cluster_radius[a] - self._cluster_radius[b]
            lower = np.minimum(d[:-1], d[1:]) - c_slack[:, a] - c_slack[:, b] - self.self_margin
            near = lower < threshold
            np.minimum(bound, np.where(near, np.inf, lower).min(axis=1), out=bound)

            def self_lower(col, intervals):
                i, j = self._cluster_pairs[keys[col]].T
                sc, slack = sphere_data()
                at = np.union1d(intervals, intervals + 1)
                gap = np.sqrt(sum((sc[k][at][:, i] - sc[k][at][:, j]) ** 2 for k in range(3)))
                d = gap - self.radii[i] - self.radii[j]
                row = np.searchsorted(at, intervals)
                lo = np.minimum(d[row], d[row + 1])
                lo = lo - slack[intervals][:, i] - slack[intervals][:, j]
                return np.min(lo, axis=1) - self.self_margin

            refine(near, self_lower)
        return bound

    def _kernel_arrays(self):
        """The model as the flat arrays of :func:`clearance_kernel.interval_bounds`."""
        if getattr(self, "_arrays", None) is None:
            kinds = {"sphere": 0, "box": 1, "cylinder": 2}
            o = self.obstacles
            sizes = np.zeros((len(o), 3))
            for k, (_, _, size, _, _) in enumerate(o):
                sizes[k, : len(size)] = size
            keys = list(self._cluster_pairs)
            counts = [len(self._cluster_pairs[key]) for key in keys]
            self._arrays = dict(
                members=np.concatenate(self._clusters).astype(np.int64),
                member_start=np.cumsum([0] + [len(c) for c in self._clusters]).astype(np.int64),
                kinds=np.array([kinds[k] for k, *_ in o], np.int64),
                Rs=np.array([X.rotation().matrix() for _, X, *_ in o]).reshape(-1, 3, 3),
                ts=np.array([X.translation() for _, X, *_ in o]).reshape(-1, 3),
                sizes=sizes,
                sphere_checked=self._checked,
                cluster_checked=np.array(
                    [[self._checked[c, k].any() for k in range(len(o))] for c in self._clusters],
                    bool,
                ).reshape(-1, len(o)),
                cpairs=np.array(keys, np.int64).reshape(-1, 2),
                pair_start=np.cumsum([0] + counts).astype(np.int64),
                spairs=(
                    np.concatenate([self._cluster_pairs[k] for k in keys])
                    if keys
                    else np.zeros((0, 2))
                ).astype(np.int64),
            )
        return self._arrays

    def interval_bounds_compiled(self, Q, threshold=0.01):
        """:meth:`interval_bounds` by the compiled loop of :mod:`clearance_kernel`."""
        from drakerelax.check import clearance_kernel

        R, p = self._body_poses(Q)
        if R.shape[1] < 2:
            return np.full(0, np.inf)
        R, p = np.ascontiguousarray(R), np.ascontiguousarray(p)
        sc = clearance_kernel.place(R, p, self._body_of, self._centre_B)
        cc = clearance_kernel.place(R, p, self._cluster_body, self._cluster_centre)
        a = self._kernel_arrays()
        return clearance_kernel.interval_bounds(
            sc,
            self.radii,
            cc,
            self._cluster_radius,
            a["members"],
            a["member_start"],
            a["kinds"],
            a["Rs"],
            a["ts"],
            a["sizes"],
            a["sphere_checked"],
            a["cluster_checked"],
            a["cpairs"],
            a["pair_start"],
            a["spairs"],
            self.min_distance,
            self.self_margin,
            threshold,
        )

    def sample_distances(self, Q):
        """Per-sample smallest distance (N,) over every checked pair, and the pair of
        names it is between (no clusters: every sphere)."""
        R, p = self._body_poses(Q)
        sc = self._place(R, p, self._body_of, self._centre_B)
        n = R.shape[1]
        best, names = np.full(n, np.inf), [("", "")] * n
        rows = np.arange(n)
        for o, obstacle in enumerate(self.obstacles):
            members = np.flatnonzero(self._checked[:, o])
            if not members.size:
                continue
            d = self._obstacle_distance(o, *sc[:, :, members]) - self.radii[members]
            k = np.argmin(d, axis=1)
            closer = d[rows, k] < best
            for m in np.flatnonzero(closer):
                names[m] = (self.sphere_names[members[k[m]]], obstacle[4])
            best = np.where(closer, d[rows, k], best)
        if self._cluster_pairs:
            i, j = np.concatenate(list(self._cluster_pairs.values())).T
            gap = np.sqrt(sum((sc[k][:, i] - sc[k][:, j]) ** 2 for k in range(3)))
            d = gap - self.radii[i] - self.radii[j]
            k = np.argmin(d, axis=1)
            closer = d[rows, k] < best
            for m in np.flatnonzero(closer):
                names[m] = (self.sphere_names[i[k[m]]], self.sphere_names[j[k[m]]])
            best = np.where(closer, d[rows, k], best)
        return best, names

    def motion_slack(self, Q):
        """Per interval of Q, the largest |c_{k+1} − c_k| / 2 + δ of any sphere: (N − 1,)."""
        R, p = self._body_poses(Q)
        sc = self._place(R, p, self._body_of, self._centre_B)
        return np.max(_slack(sc), axis=1) if sc.shape[1] > 1 else np.zeros(0)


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


def trajectory_clearance(robot, model, t, Q):
    """The final check of a sampled trajectory: Drake's distances on every sample, and
    the bound between samples from the motion of the robot's spheres (``model``)."""
    distance, pairs, self_pair = scene_graph_clearance(
        robot, Q, t, model.min_distance, model.self_collision, horizon=0.1
    )
    # Between samples: the search's own interval bound, sphere by sphere, on every sample
    # (the spheres' distances are Drake's, to 1e-15 m; tested). Reported as a distance to
    # the obstacles: the excess over the margin plus the margin.
    if len(distance) > 1:
        excess = float(np.min(model.interval_bounds_compiled(Q, threshold=np.inf)))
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
        t = np.union1d(sample_times(trajectory.duration, sample_rate_hz), np.asarray(via_times))
        Q = trajectory.positions(t)
        clearance = trajectory_clearance(self.robot, self.model, t, Q)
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
