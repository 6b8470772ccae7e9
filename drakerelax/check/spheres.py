"""The search's clearance model: the robot's collision geometry as spheres against the
obstacles, in numpy, with the compiled interval bound of :mod:`clearance_kernel`.

The spheres and obstacles come from :mod:`drakerelax.check.collision_geometry` (exact
for hand-placed spheres; a cover that reaches at most ``robot.sphere_tolerance`` beyond
any other shape, so the model errs on the safe side by at most that). Sphere-to-obstacle
signed distances are computed over all sampled configurations at once (sphere:
|c − o| − r − ρ; box and cylinder: the point's signed distance to the solid minus ρ).
Collision filters are read from Drake's scene graph, so the pairs are Drake's. The bound
between samples is that of :mod:`drakerelax.check.clearance`'s docstring.
"""

import numpy as np
from pydrake.multibody.tree import BodyIndex

from drakerelax.check.collision_geometry import collision_geometry, moving_bodies, short_name
from drakerelax.errors import ModelError
from drakerelax.robot.chain import chain_poses, joint_path, serial_chain

_short_name = short_name  # the name clearance.py and older callers import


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
        #: The spheres and obstacles read from the scene graph (and what was covered).
        self.geometry = collision_geometry(robot, self._moving_bodies(plant, robot))
        spheres, obstacles = self.geometry.spheres, self.geometry.obstacles
        self.obstacles = obstacles
        self.bodies = sorted({s[0] for s in spheres})
        self._chains = self._relative_chains(plant)
        body_of = np.array([self.bodies.index(s[0]) for s in spheres], int)
        centre_B = np.array([s[1] for s in spheres], float).reshape(-1, 3)
        self.radii = np.array([s[2] for s in spheres], float)
        ids = [s[3] for s in spheres]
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
        # What Drake would check: pairs not filtered in the scene graph, asked once per
        # pair of geometries (a covered shape gives many spheres of one geometry).
        geometries = list(dict.fromkeys(ids))
        g_of = np.array([geometries.index(g) for g in ids], int)
        self._checked = np.array(
            [[not inspector.CollisionFiltered(g, o[3]) for o in obstacles] for g in geometries],
            bool,
        ).reshape(len(geometries), len(obstacles))[g_of]
        self._cluster_pairs = {}  # (cluster a, cluster b) -> sphere pairs (P, 2)
        if self.self_collision:
            allowed = np.array(
                [
                    [g != h and not inspector.CollisionFiltered(g, h) for h in geometries]
                    for g in geometries
                ],
                bool,
            ).reshape(len(geometries), len(geometries))
            for a in range(len(clusters)):
                for b in range(a + 1, len(clusters)):
                    i, j = np.meshgrid(clusters[a], clusters[b], indexing="ij")
                    keep = allowed[g_of[i], g_of[j]]
                    if keep.any():
                        self._cluster_pairs[(a, b)] = np.column_stack([i[keep], j[keep]])
        self._arrays = self._kernel_arrays()

    #: The robot's bodies (kept as a method: clearance.py calls it so).
    _moving_bodies = staticmethod(moving_bodies)

    # -- geometry ---------------------------------------------------------------------
    def _relative_chains(self, plant):
        """For each body (shallowest first): the nearest ancestor among the bodies (or
        -1, the world) and the chain from it, so that all poses take one pass."""
        ancestors = {}
        for b in self.bodies:
            # The bodies between the world and b, nearest first (welds either way round).
            path = joint_path(plant, plant.get_body(BodyIndex(b))) or []
            ancestors[b] = [
                int((joint.parent_body() if forward else joint.child_body()).index())
                for joint, forward in reversed(path)
            ]
        self.bodies = sorted(self.bodies, key=lambda b: len(ancestors[b]))  # shallowest first
        chains = []
        for b in self.bodies:
            parent = next((a for a in ancestors[b] if a in self.bodies), None)
            start = plant.get_body(BodyIndex(parent)) if parent is not None else None
            chain = serial_chain(plant, plant.get_body(BodyIndex(b)).body_frame(), start)
            if chain is None:
                raise ModelError(
                    "robot.model: the clearance check needs revolute, prismatic and fixed "
                    f"joints between the world and body '{plant.get_body(BodyIndex(b)).name()}'"
                )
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
        kinds = {"sphere": 0, "box": 1, "cylinder": 2}
        o = self.obstacles
        sizes = np.zeros((len(o), 3))
        for k, (_, _, size, _, _) in enumerate(o):
            sizes[k, : len(size)] = size
        keys = list(self._cluster_pairs)
        counts = [len(self._cluster_pairs[key]) for key in keys]
        return dict(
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
                np.concatenate([self._cluster_pairs[k] for k in keys]) if keys else np.zeros((0, 2))
            ).astype(np.int64),
        )

    def interval_bounds_compiled(self, Q, threshold=0.01, active=None):
        """:meth:`interval_bounds` by the compiled loop of :mod:`clearance_kernel`;
        ``active`` (N − 1, 5) int64, when given, is filled with each interval's minimising
        term (``clearance_kernel.ACTIVE_FIELDS``)."""
        if np.atleast_2d(Q).shape[0] < 2:
            return np.full(0, np.inf)
        return self.bounds_of_centres(*self.placed_centres(Q), threshold, active)

    def placed_centres(self, Q):
        """World centres of the spheres (N, S, 3) and of the clusters' bounding spheres
        (N, C, 3) at the configurations Q (N, nq)."""
        from drakerelax.check import clearance_kernel

        R, p = (np.ascontiguousarray(a) for a in self._body_poses(Q))
        return (
            clearance_kernel.place(R, p, self._body_of, self._centre_B),
            clearance_kernel.place(R, p, self._cluster_body, self._cluster_centre),
        )

    def bounds_of_centres(self, sc, cc, threshold=0.01, active=None):
        """:meth:`interval_bounds_compiled` from :meth:`placed_centres`."""
        from drakerelax.check import clearance_kernel

        if active is None:
            active = np.zeros((0, 5), np.int64)
        a = self._arrays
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
            active,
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
