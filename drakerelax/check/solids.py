"""Collision shapes as solids that answer distance questions, for the sphere cover.

Each solid, in its geometry frame, gives

* ``signed(points)``: the signed distance, positive inside. Exact inside (the depth
  below the surface); outside it may *under*-state the distance but keeps the sign.
  Both are what the cover needs: a sphere of radius depth + tolerance about an inside
  point stays within the tolerance of the solid, and a cell farther outside than the
  stated distance surely misses the solid.
* ``closest(points)``: the exact nearest points of the solid to points outside it.
* ``bounds``: an axis-aligned box (lo, hi) around it, ``key``: its content for the
  cache, and ``excess`` (m): how far the solid may reach beyond the Drake shape it
  stands for (0 except for an ellipsoid, replaced by a circumscribed polytope).

Boxes, cylinders and capsules are exact closed forms. Meshes and convex shapes are
their convex hull (Drake's own ``GetConvexHull()``, which is what Drake's proximity
queries use for a mesh): inside, the smallest distance to the facets' planes; outside,
the largest plane distance (a lower bound) and, for ``closest``, the nearest point on
the hull's triangles (Ericson, *Real-Time Collision Detection* §5.1.5).
"""

import math

import numpy as np
from pydrake.geometry import Box, Capsule, Convex, Cylinder, Ellipsoid, Mesh
from scipy.spatial import ConvexHull, HalfspaceIntersection

from drakerelax.errors import ModelError


class BoxSolid:
    def __init__(self, size):
        self.half = 0.5 * np.asarray(size, float)
        self.bounds = (-self.half, self.half)
        self.key = ("box", self.half)
        self.excess = 0.0

    def signed(self, p):
        q = np.abs(p) - self.half
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
        return -(outside + np.minimum(q.max(axis=-1), 0.0))

    def closest(self, p):
        return np.clip(p, -self.half, self.half)


class CylinderSolid:
    """Drake's cylinder: ``radius`` about z, ``length`` along z, centred."""

    def __init__(self, radius, length):
        self.radius, self.half_length = float(radius), 0.5 * float(length)
        h = np.array([self.radius, self.radius, self.half_length])
        self.bounds = (-h, h)
        self.key = ("cylinder", self.radius, self.half_length)
        self.excess = 0.0

    def signed(self, p):
        q = np.stack([np.hypot(p[:, 0], p[:, 1]) - self.radius, np.abs(p[:, 2]) - self.half_length])
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=0)
        return -(outside + np.minimum(q.max(axis=0), 0.0))

    def closest(self, p):
        rho = np.hypot(p[:, 0], p[:, 1])
        scale = np.where(rho > self.radius, self.radius / np.maximum(rho, 1e-300), 1.0)
        z = np.clip(p[:, 2], -self.half_length, self.half_length)
        return np.column_stack([p[:, 0] * scale, p[:, 1] * scale, z])


class CapsuleSolid:
    """Drake's capsule: the points within ``radius`` of the z segment of ``length``."""

    def __init__(self, radius, length):
        self.radius, self.half_length = float(radius), 0.5 * float(length)
        h = np.array([self.radius, self.radius, self.half_length + self.radius])
        self.bounds = (-h, h)
        self.key = ("capsule", self.radius, self.half_length)
        self.excess = 0.0

    def _axis_point(self, p):
        return np.column_stack(
            [
                np.zeros(len(p)),
                np.zeros(len(p)),
                np.clip(p[:, 2], -self.half_length, self.half_length),
            ]
        )

    def signed(self, p):
        return self.radius - np.linalg.norm(p - self._axis_point(p), axis=1)

    def closest(self, p):
        a = self._axis_point(p)
        d = p - a
        n = np.linalg.norm(d, axis=1, keepdims=True)
        return a + d * np.minimum(1.0, self.radius / np.maximum(n, 1e-300))


class PolytopeSolid:
    """The convex hull of ``vertices`` (M, 3)."""

    def __init__(self, vertices, key=None):
        vertices = np.asarray(vertices, float)
        try:
            hull = ConvexHull(vertices)
        except Exception as error:  # scipy's QhullError: flat or too few points
            first = str(error).strip().splitlines()[0] if str(error).strip() else "qhull"
            raise ModelError(f"the convex hull is degenerate ({first})") from None
        self.normals = hull.equations[:, :3]
        self.offsets = -hull.equations[:, 3]  # n·x ≤ offset inside
        self.triangles = vertices[hull.simplices]  # (F, 3, 3)
        self.bounds = (vertices.min(axis=0), vertices.max(axis=0))
        self.key = key if key is not None else ("hull", vertices[hull.vertices])
        self.excess = 0.0

    def signed(self, p, chunk=4096):
        # In chunks: points × facets at once would be gigabytes on a fine octree level.
        out = np.empty(len(p))
        for start in range(0, len(p), chunk):
            block = p[start : start + chunk]
            out[start : start + chunk] = np.min(self.offsets - block @ self.normals.T, axis=1)
        return out

    def closest(self, p, chunk=256):
        out = np.empty_like(p)
        for start in range(0, len(p), chunk):
            block = p[start : start + chunk]
            points = _closest_on_triangles(block[:, None, :], self.triangles)  # (n, F, 3)
            d = np.linalg.norm(points - block[:, None, :], axis=2)
            out[start : start + chunk] = points[np.arange(len(block)), np.argmin(d, axis=1)]
        return out


def _dot(a, b):
    return np.einsum("...k,...k->...", a, b)


def _closest_on_triangles(p, tri):
    """Nearest points of triangles ``tri`` (F, 3, 3) to points ``p`` (n, 1, 3): (n, F, 3)."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    ab, ac = b - a, c - a
    ap, bp, cp = p - a, p - b, p - c
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        v_ab = d1 / (d1 - d3)
        w_ac = d2 / (d2 - d6)
        w_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        denom = 1.0 / (va + vb + vc)
        v, w = vb * denom, vc * denom
    e = lambda s: s[..., None]  # noqa: E731
    # In Ericson's order: the first region that holds wins.
    conditions = [
        (d1 <= 0) & (d2 <= 0),
        (d3 >= 0) & (d4 <= d3),
        (vc <= 0) & (d1 >= 0) & (d3 <= 0),
        (d6 >= 0) & (d5 <= d6),
        (vb <= 0) & (d2 >= 0) & (d6 <= 0),
        (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0),
    ]
    choices = [
        np.broadcast_to(a, ap.shape),
        np.broadcast_to(b, ap.shape),
        a + e(v_ab) * ab,
        np.broadcast_to(c, ap.shape),
        a + e(w_ac) * ac,
        b + e(w_bc) * (c - b),
    ]
    inside = a + e(v) * ab + e(w) * ac
    return np.select([e(k) for k in conditions], choices, default=inside)


def _ellipsoid_polytope(a, b, c, subdivisions=3):
    """A polytope containing the ellipsoid with semi-axes (a, b, c), and how far it
    reaches beyond it (m): the ellipsoid's tangent planes at the images of unit
    directions m_i, i.e. A·{y : m_i·y ≤ 1} with A = diag(a, b, c); the polytope's
    farthest vertex from the unit sphere, R, gives the excess max(a, b, c)·(R − 1)."""
    directions = _icosphere(subdivisions)
    halfspaces = np.column_stack([directions, -np.ones(len(directions))])
    corners = HalfspaceIntersection(halfspaces, np.zeros(3)).intersections
    reach = float(np.max(np.linalg.norm(corners, axis=1)))
    vertices = corners * np.array([a, b, c])
    solid = PolytopeSolid(vertices, key=("ellipsoid", a, b, c, subdivisions))
    solid.excess = max(a, b, c) * (reach - 1.0)
    return solid


def _icosphere(subdivisions):
    t = (1.0 + math.sqrt(5.0)) / 2.0
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t)]
    v += [(0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    points = np.array(v, float)
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    for _ in range(subdivisions):
        hull = ConvexHull(points)
        edges = {tuple(sorted((s[i], s[(i + 1) % 3]))) for s in hull.simplices for i in range(3)}
        mids = np.array([points[i] + points[j] for i, j in edges])
        points = np.vstack([points, mids / np.linalg.norm(mids, axis=1, keepdims=True)])
    return points


def solid_of(shape):
    """The solid of a Drake shape other than a sphere, or None when unsupported."""
    if isinstance(shape, Box):
        return BoxSolid([shape.width(), shape.depth(), shape.height()])
    if isinstance(shape, Cylinder):
        return CylinderSolid(shape.radius(), shape.length())
    if isinstance(shape, Capsule):
        return CapsuleSolid(shape.radius(), shape.length())
    if isinstance(shape, Ellipsoid):
        return _ellipsoid_polytope(shape.a(), shape.b(), shape.c())
    if isinstance(shape, (Mesh, Convex)):
        try:
            hull = shape.GetConvexHull()
        except RuntimeError as error:  # a format Drake cannot read, a flat mesh
            first = str(error).strip().splitlines()[0] if str(error).strip() else "failed"
            raise ModelError(f"its convex hull cannot be computed: {first}") from None
        vertices = np.array([hull.vertex(i) for i in range(hull.num_vertices())])
        return PolytopeSolid(vertices)
    return None
