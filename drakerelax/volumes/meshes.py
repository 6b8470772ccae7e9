"""Closed triangle meshes of the volumes' true shapes, for drawing them.

Each function returns ``(vertices (N, 3), faces (M, 3) int32)`` with outward-facing
triangles.
"""

import math

import numpy as np

from drakerelax.volumes.geometry import basis


def shell_sector_mesh(
    apex, direction, radius, distance_tolerance, angle_tolerance, rings=6, segments=36
):
    """Closed triangle mesh of a truncated-cone via-volume.

    The set of points a + r·d with r0 − δ ≤ r ≤ r0 + δ and ∠(d, direction) ≤ α: two
    spherical caps joined by the conical band at angle α.
    """
    d, e1, e2 = basis(direction)
    apex = np.asarray(apex, float)
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    theta = np.linspace(0.0, angle_tolerance, rings + 1)[1:]
    vertices, faces = [], []

    def cap(r, outward):
        start = len(vertices)
        vertices.append(apex + r * d)
        for th in theta:
            for ph in phi:
                u = math.cos(th) * d + math.sin(th) * (math.cos(ph) * e1 + math.sin(ph) * e2)
                vertices.append(apex + r * u)

        def ring(k, j):
            return start + 1 + k * segments + j % segments

        triangles = [(start, ring(0, j), ring(0, j + 1)) for j in range(segments)]
        for k in range(rings - 1):
            for j in range(segments):
                a, b, c, e = ring(k, j), ring(k, j + 1), ring(k + 1, j), ring(k + 1, j + 1)
                triangles.extend([(a, c, b), (b, c, e)])
        faces.extend(triangles if outward else [(a, c, b) for a, b, c in triangles])
        return lambda j: ring(rings - 1, j)

    outer = cap(radius + distance_tolerance, True)
    inner = cap(radius - distance_tolerance, False)
    for j in range(segments):  # the conical band between the caps' rims
        faces.extend([(outer(j), inner(j), outer(j + 1)), (outer(j + 1), inner(j), inner(j + 1))])
    return np.array(vertices, float), np.array(faces, np.int32)


def sphere_mesh(centre, radius, rings=12, segments=24):
    """Closed triangle mesh of a sphere (a UV sphere)."""
    centre = np.asarray(centre, float)
    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    ring_points = [
        centre
        + radius
        * np.column_stack(
            [np.sin(th) * np.cos(phi), np.sin(th) * np.sin(phi), np.full(segments, np.cos(th))]
        )
        for th in theta
    ]
    vertices = np.vstack([centre + [0, 0, radius]] + ring_points + [centre - [0, 0, radius]])
    bottom = len(vertices) - 1

    def ring(k, j):
        return 1 + k * segments + j % segments

    faces = [(0, ring(0, j), ring(0, j + 1)) for j in range(segments)]
    for k in range(len(theta) - 1):
        for j in range(segments):
            a, b, c, e = ring(k, j), ring(k, j + 1), ring(k + 1, j), ring(k + 1, j + 1)
            faces.extend([(a, c, b), (b, c, e)])
    last = len(theta) - 1
    faces.extend((bottom, ring(last, j + 1), ring(last, j)) for j in range(segments))
    return vertices, np.array(faces, np.int32)


def cone_mesh(tip, axis, half_angle, length, segments=24):
    """Triangle mesh of a closed cone with its tip at ``tip`` opening along ``axis``."""
    d, e1, e2 = basis(axis)
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    radius = length * math.tan(half_angle)
    centre = np.asarray(tip, float) + length * d
    rim = [centre + radius * (math.cos(ph) * e1 + math.sin(ph) * e2) for ph in phi]
    vertices = np.array([tip, centre] + rim, float)
    faces = []
    for j in range(segments):
        a, b = 2 + j, 2 + (j + 1) % segments
        faces.extend([(0, b, a), (1, a, b)])
    return vertices, np.array(faces, np.int32)
