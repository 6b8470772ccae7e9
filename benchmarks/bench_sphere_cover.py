"""Collision spheres generated from geometry: how many, and how long the first run takes.

For each shape and tolerance τ, :func:`drakerelax.check.sphere_cover.sphere_cover` (no
cache) is timed, and the count of spheres and the largest radius printed. The cover is
cached by content hash, so this is paid once per model and tolerance.

    .venv/bin/python benchmarks/bench_sphere_cover.py [--tolerances 0.01 0.02]
"""

import argparse
import time

from pydrake.geometry import Box, Capsule, Cylinder

from drakerelax.check.solids import PolytopeSolid, solid_of
from drakerelax.check.sphere_cover import sphere_cover


def shapes():
    import numpy as np

    rng = np.random.default_rng(0)
    directions = rng.normal(size=(400, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    link = directions * [0.6, 0.18, 0.15]  # a KR-210-class upper arm's hull, about
    return {
        "box 0.3 x 0.2 x 0.1 m": solid_of(Box(0.3, 0.2, 0.1)),
        "cylinder r 0.05, l 0.3 m": solid_of(Cylinder(0.05, 0.3)),
        "capsule r 0.05, l 0.3 m": solid_of(Capsule(0.05, 0.3)),
        "box 1.2 x 0.3 x 0.3 m": solid_of(Box(1.2, 0.3, 0.3)),
        "hull of 400 points, 1.2 x 0.36 x 0.3 m": PolytopeSolid(link),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tolerances", type=float, nargs="+", default=[0.01, 0.02])
    args = parser.parse_args()
    for name, solid in shapes().items():
        for tol in args.tolerances:
            started = time.perf_counter()
            centres, radii = sphere_cover(solid, tol)
            seconds = time.perf_counter() - started
            print(
                f"{name:40s} τ = {1000 * tol:4.0f} mm: {len(radii):5d} spheres "
                f"(largest r {radii.max():.3f} m) in {seconds:6.2f} s"
            )


if __name__ == "__main__":
    main()
