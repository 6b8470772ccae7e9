"""The variables of a search step and the linear constraints of the parameter sets.

A step ``d`` moves every free volume coordinate (scaled by its range, so 1.0 crosses
the whole range) and, when the law is optimised jointly, every interior node of a
``nodes`` law (scaled by the node spacing). The volumes' parameter sets are boxes with
curved parts -- a tilt disk on cones and pose balls, a position ball on pose balls --
which a linear program sees through a polygonal *inner* approximation, so an LP step
stays inside; each step is then projected exactly by ``volume.project``.
"""

import math

import numpy as np

from drakerelax.motion import Nodes
from drakerelax.volumes import PoseBall, TruncatedCone


def _polygon(count):
    """Unit normals of a regular polygon and the factor c = cos(π/m) such that
    {n·x ≤ cR} lies inside the disk of radius R."""
    angles = 2 * math.pi * np.arange(count) / count
    return np.column_stack([np.cos(angles), np.sin(angles)]), math.cos(math.pi / count)


def _fibonacci(count):
    k = np.arange(count) + 0.5
    z = 1 - 2 * k / count
    phi = math.pi * (1 + 5**0.5) * k
    rho = np.sqrt(1 - z * z)
    return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])


def _sphere(count):
    """Fibonacci unit normals and a factor c such that {n·x ≤ cR} lies inside the ball of
    radius R: c = cos of the covering angle (measured on a dense set of directions)."""
    normals = _fibonacci(count)
    nearest = np.max(_fibonacci(20000) @ normals.T, axis=1)
    covering = np.max(np.arccos(np.clip(nearest, -1, 1)))
    return normals, math.cos(covering + 1e-3)


DISK, DISK_FACTOR = _polygon(24)
BALL, BALL_FACTOR = _sphere(96)


def curved_groups(volume):
    """The curved parts of a volume's parameter set: ``(normals, radius·factor,
    coordinates)`` for each disk or ball among its coordinates."""
    groups = []
    volume = getattr(volume, "volume", volume)  # a redundant arm's: its own coordinates first
    if isinstance(volume, TruncatedCone) and volume.upper[1] > 0:
        groups.append((DISK, volume.upper[1] * DISK_FACTOR, (1, 2)))
    if isinstance(volume, PoseBall):
        if volume.upper[0] > 0:
            groups.append((BALL, volume.upper[0] * BALL_FACTOR, (0, 1, 2)))
        if volume.upper[3] > 0:
            groups.append((DISK, volume.upper[3] * DISK_FACTOR, (3, 4)))
    return groups


class StepSpace:
    """The variables of a step: free volume coordinates, then interior law nodes.

    Parameters
    ----------
    volumes : list of ViaVolume
    law_nodes : int
        Node count of a jointly optimised law (0: the law is fixed).
    """

    def __init__(self, volumes, law_nodes=0):
        self.volumes = volumes
        self.coords = []  # (volume, coordinate, range, wraps)
        self.groups = []  # (normals, bound, [(volume, coordinate)])
        for i, v in enumerate(volumes):
            span = np.asarray(v.upper, float) - np.asarray(v.lower, float)
            free_roll = isinstance(getattr(v, "volume", v), PoseBall) and v.roll_free
            self.coords += [
                (i, j, span[j], free_roll and j == 5)
                for j in range(v.num_parameters)
                if span[j] > 0
            ]
            for normals, bound, members in curved_groups(v):
                self.groups.append((normals, bound, [(i, j) for j in members]))
        self.index = {(i, j): k for k, (i, j, _, _) in enumerate(self.coords)}
        self.n_path = len(self.coords)
        self.n_law = max(law_nodes - 2, 0)
        self.n = self.n_path + self.n_law
        self.spacing = 1.0 / (law_nodes - 1) if law_nodes else 1.0

    def apply(self, u, law, d):
        """Parameters and law after the scaled step ``d``, projected exactly.

        Raises
        ------
        MotionLawError
            When the law's nodes would no longer be monotone.
        """
        # Only the volumes the step moves are copied and projected: the others keep
        # their arrays, so the evaluator sees them unchanged and keeps their IK (a
        # Jacobian column moves one volume; projecting all 21 cost more than its IK).
        u = list(u)
        moved = set()
        for k, (i, j, span, _) in enumerate(self.coords):
            if d[k] != 0:
                if i not in moved:
                    u[i] = u[i].copy()
                    moved.add(i)
                u[i][j] += span * d[k]
        for i in moved:
            u[i] = self.volumes[i].project(u[i])
        if self.n_law:
            values = law.values.copy()
            values[1:-1] = np.clip(values[1:-1] + self.spacing * d[self.n_path :], 0, 1)
            law = Nodes(law.duration, values)
        return u, law

    def step_of(self, k, u, u_new):
        """The scaled step variable ``k`` actually took from ``u`` to ``u_new``."""
        i, j, span, _ = self.coords[k]
        return (u_new[i][j] - u[i][j]) / span

    def constraints(self, u, law, delta):
        """Bounds ``lo ≤ d ≤ hi`` (trust region ∩ boxes) and rows ``A d ≤ b`` (inner
        polygons of the curved parts; monotone law nodes)."""
        lo, hi = np.full(self.n, -delta), np.full(self.n, delta)
        for k, (i, j, span, wraps) in enumerate(self.coords):
            if not wraps:
                v = self.volumes[i]
                lo[k] = max(lo[k], (v.lower[j] - u[i][j]) / span)
                hi[k] = min(hi[k], (v.upper[j] - u[i][j]) / span)
        rows, rhs = [], []
        for normals, bound, members in self.groups:
            x = np.array([u[i][j] for i, j in members])
            A = np.zeros((len(normals), self.n))
            for c, (i, j) in enumerate(members):
                if (i, j) in self.index:
                    k = self.index[(i, j)]
                    A[:, k] = normals[:, c] * self.coords[k][2]
            # A current point between the polygon and the exact boundary may stay.
            rows.append(A)
            rhs.append(np.maximum(bound, normals @ x) - normals @ x)
        if self.n_law:
            # Node k+1 minus node k stays above a small gap (interior nodes only move).
            gap = 1e-3 * self.spacing
            A = np.zeros((self.n_law + 1, self.n))
            for m in range(self.n_law + 1):
                if m < self.n_law:
                    A[m, self.n_path + m] = self.spacing
                if m > 0:
                    A[m, self.n_path + m - 1] = -self.spacing
            rows.append(-A)
            rhs.append(np.diff(law.values) - gap)
        hi = np.maximum(hi, lo)  # round-off at a bound
        if not rows:
            return lo, hi, np.zeros((0, self.n)), np.zeros(0)
        return lo, hi, np.vstack(rows), np.concatenate(rhs)

    def fd_signs(self, u, k, h):
        """The finite-difference steps to try for variable ``k``: ±h, first the one that
        projection leaves intact (at a bound or on a disk's rim a step outwards is
        clipped, or moves the pair)."""
        if k >= self.n_path:
            return (h, -h)
        i, j, span, _ = self.coords[k]
        distortion = []
        for step in (h, -h):
            intended = u[i].copy()
            intended[j] += step * span
            moved = self.volumes[i].project(intended)
            distortion.append(np.max(np.abs(moved - intended)) / span)
        return (h, -h) if distortion[0] <= distortion[1] else (-h, h)
