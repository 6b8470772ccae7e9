"""Meshes of the report's own glyphs (the volumes draw themselves:
:mod:`drakerelax.volumes.meshes`)."""

import numpy as np

from drakerelax.volumes.geometry import basis


def tube_mesh(points, radius, segments=8):
    """Triangle mesh of a thin open tube along a polyline ``points`` (N, 3)."""
    points = np.asarray(points, float)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-9])
    points = points[keep]
    tangents = np.gradient(points, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    _, normal, _ = basis(tangents[0])
    rings = []
    for p, t in zip(points, tangents):
        normal = normal - np.dot(normal, t) * t  # carried along, so the tube never twists
        normal /= np.linalg.norm(normal)
        binormal = np.cross(t, normal)
        rings.append(p + radius * (np.cos(phi)[:, None] * normal + np.sin(phi)[:, None] * binormal))
    vertices = np.vstack(rings)
    faces = []
    for k in range(len(points) - 1):
        for j in range(segments):
            a, b = k * segments + j, k * segments + (j + 1) % segments
            faces.extend([(a, b, a + segments), (b, b + segments, a + segments)])
    return vertices, np.array(faces, np.int32).reshape(-1, 3)
