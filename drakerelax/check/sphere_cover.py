"""Collision spheres from any geometry: a conservative cover whose over-cover is bounded.

For a solid S (a collision shape, :mod:`drakerelax.check.solids`) and a tolerance τ,
the spheres returned contain every point of S, and every point of every sphere lies
within τ of S:

* **Within τ.** Each sphere is centred at a point c of S with radius depth(c) + τ, where
  depth(c) is c's exact distance below the surface: the ball of radius depth(c) about c
  lies in S, so every point of the sphere is within τ of S. (A centre on the surface
  gets radius τ.)
* **Containing S.** An octree of cells over S's bounding cube: a cell of half-diagonal ρ
  about g is dropped when g is more than ρ outside S (the cell misses S), kept as a leaf
  when a candidate sphere contains it (|g − c| + ρ ≤ r), else split. Once ρ ≤ τ/2,
  every cell that meets S is contained in a sphere of the kind above: the one about g
  when g is inside (r ≥ τ ≥ 2ρ), else the one about g's nearest point of S (r = τ,
  |g − c| ≤ ρ). So every point of S lies in a leaf and every leaf in a candidate; a
  greedy set cover (the sphere containing the most leaves not yet contained, first)
  keeps few of the candidates, and still every leaf.

The candidates are a grid of points inside S (deep ones reach whole faces within τ)
and the spheres of the cells that needed their own. A cover is cached by the content
hash of the solid, τ and :data:`VERSION` (:mod:`drakerelax.io.cache`): the first run on a
model pays for it, once.
"""

import heapq
import math

import numpy as np
from scipy.spatial import cKDTree

from drakerelax.check.solids import solid_of
from drakerelax.errors import ModelError
from drakerelax.io.cache import content_key, load_arrays, store_arrays
from drakerelax.robot.robot import SPHERE_TOLERANCE_M

#: The default over-cover bound (m): ``robot.sphere_tolerance``.
DEFAULT_TOLERANCE = SPHERE_TOLERANCE_M
#: Bump when the construction changes: part of every cache key.
VERSION = 1
#: About this many inside grid points are tried as centres (more: fewer spheres, slower).
CANDIDATES = 4000
#: While the octree is built, each cell is tested against this many nearest candidates.
NEAREST = 16
#: Smallest cells: half-diagonal ≤ this × τ (< 1/2, so the last spheres fit with room).
_SMALLEST = 0.45
#: Cells that reach the surface are split until their half-diagonal is ≤ this × τ.
FINE = 0.3
#: Relative room kept in every containment test, against round-off.
_ROOM = 1e-9
_CORNERS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)


def sphere_cover(solid, tolerance):
    """Spheres (centres (M, 3), radii (M,)) containing ``solid``, each point of them within
    ``tolerance`` (m) of it (see the module docstring)."""
    tol = float(tolerance) - solid.excess
    if not tol > 0:
        raise ModelError(
            f"robot.sphere_tolerance: {tolerance:g} m is below the shape's "
            f"own approximation {solid.excess:.3g} m"
        )
    lo, hi = (np.asarray(b, float) for b in solid.bounds)
    centres, radii = _grid_candidates(solid, lo, hi, tol)
    leaves, leaf_rho, extra_c, extra_r = _octree(solid, lo, hi, tol, centres, radii)
    centres = np.vstack([centres] + extra_c)
    radii = np.concatenate([radii] + extra_r)
    chosen = _greedy_cover(centres, radii, leaves, leaf_rho)
    return centres[chosen], radii[chosen]


def _grid_candidates(solid, lo, hi, tol):
    extent = np.maximum(hi - lo, 1e-9)
    step = max(0.5 * tol, (np.prod(np.maximum(extent, tol)) / CANDIDATES) ** (1 / 3))
    counts = np.maximum(1, np.ceil(extent / step).astype(int))
    axes = [lo[k] + (np.arange(counts[k]) + 0.5) * extent[k] / counts[k] for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    depth = solid.signed(grid)
    inside = depth >= 0.0
    return grid[inside], depth[inside] + tol


def _octree(solid, lo, hi, tol, centres, radii):
    """Leaves (centres, half-diagonals) covering the solid, each contained in a candidate
    (the grid's, or one of the extra spheres returned with them)."""
    tree = cKDTree(centres) if len(centres) else None
    half = 0.5 * float(np.max(hi - lo)) * (1 + 1e-9) + 1e-12
    cells = (0.5 * (lo + hi))[None]
    leaves, leaf_rho, extra_c, extra_r = [], [], [], []
    while len(cells):
        rho = half * math.sqrt(3.0)
        depth = solid.signed(cells)
        meets = depth >= -rho
        cells, depth = cells[meets], depth[meets]
        covered = np.zeros(len(cells), bool)
        if tree is not None and len(cells):
            dist, idx = tree.query(cells, k=min(NEAREST, tree.n))
            dist, idx = dist.reshape(len(cells), -1), idx.reshape(len(cells), -1)
            covered = np.any(radii[idx] - dist >= rho * (1 + _ROOM), axis=1)
        own = ~covered & (depth >= 0.0) & (depth + tol >= rho * (1 + _ROOM))
        # A cell that reaches the surface stays a leaf only when small: its size is
        # taken off the tolerance of every sphere that may contain it.
        small = (depth >= rho) | (rho <= FINE * tol)
        covered &= small
        own &= small
        extra_c.append(cells[own])
        extra_r.append(depth[own] + tol)
        done = covered | own
        leaves.append(cells[done])
        leaf_rho.append(np.full(int(done.sum()), rho))
        rest = cells[~done]
        if rho <= FINE * tol:
            # Centres outside: the sphere about the nearest point of the solid, radius τ.
            nearest = solid.closest(rest)
            near = np.linalg.norm(rest - nearest, axis=1) <= rho
            extra_c.append(nearest[near])
            extra_r.append(np.full(int(near.sum()), tol))
            leaves.append(rest[near])
            leaf_rho.append(np.full(int(near.sum()), rho))
            break
        half *= 0.5
        cells = (rest[:, None, :] + half * _CORNERS[None]).reshape(-1, 3)
    return np.vstack(leaves), np.concatenate(leaf_rho), extra_c, extra_r


def _greedy_cover(centres, radii, leaves, leaf_rho, chunk=256):
    """Indices of candidates that contain every leaf, chosen greedily."""
    tree = cKDTree(leaves)
    members = []
    for start in range(0, len(centres), chunk):
        c, r = centres[start : start + chunk], radii[start : start + chunk]
        lists = tree.query_ball_point(c, r - leaf_rho.min())
        lengths = np.fromiter(map(len, lists), np.int64, len(lists))
        if not lengths.sum():
            members += [np.zeros(0, np.int32)] * len(lists)
            continue
        found = np.concatenate([np.asarray(x, np.int64) for x in lists if x])
        owner = np.repeat(np.arange(len(lists)), lengths)
        gap = r[owner] - np.linalg.norm(leaves[found] - c[owner], axis=1)
        inside = gap >= leaf_rho[found]
        kept = np.bincount(owner[inside], minlength=len(lists))
        members += np.split(found[inside].astype(np.int32), np.cumsum(kept)[:-1])
    uncovered = np.ones(len(leaves), bool)
    heap = [(-len(m), i) for i, m in enumerate(members) if len(m)]
    heapq.heapify(heap)
    chosen = []
    while heap and uncovered.any():
        _, i = heapq.heappop(heap)
        gain = int(np.count_nonzero(uncovered[members[i]]))
        if gain == 0:
            continue
        if heap and gain < -heap[0][0]:
            heapq.heappush(heap, (-gain, i))  # lazy: its gain went stale
            continue
        chosen.append(i)
        uncovered[members[i]] = False
    if uncovered.any():  # every leaf was made one by a candidate that contains it
        raise AssertionError("sphere cover: a cell is left uncovered")
    return np.array(chosen, int)


def cached_cover(solid, tolerance):
    """:func:`sphere_cover`, from the cache when it holds this solid and tolerance."""
    key = content_key("sphere_cover", VERSION, float(tolerance), *solid.key)
    stored = load_arrays("spheres", key)
    if stored is not None and {"centres", "radii"} <= set(stored):
        return stored["centres"], stored["radii"]
    centres, radii = sphere_cover(solid, tolerance)
    store_arrays("spheres", key, centres=centres, radii=radii)
    return centres, radii


def shape_spheres(shape, tolerance, where):
    """Spheres (centres in the geometry frame (M, 3), radii (M,)) for a Drake shape: a
    sphere is itself, any other supported shape its cached cover."""
    from pydrake.geometry import Sphere

    if isinstance(shape, Sphere):
        return np.zeros((1, 3)), np.array([shape.radius()])
    try:
        solid = solid_of(shape)
    except ModelError as error:
        raise ModelError(f"robot.model: collision geometry {where}: {error}") from None
    if solid is None:
        raise ModelError(
            f"robot.model: collision geometry {where} is a {type(shape).__name__}; the "
            "clearance check covers spheres, boxes, cylinders, capsules, ellipsoids and meshes"
        )
    try:
        return cached_cover(solid, tolerance)
    except ModelError as error:
        raise ModelError(f"robot.model: collision geometry {where}: {error}") from None
