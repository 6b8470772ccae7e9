"""The search's clearance bound as one compiled loop (numba).

:meth:`drakerelax.check.clearance.SphereModel.interval_bounds` computes the same bound
with numpy; on the patient scenario (106 robot spheres, 2 obstacles, 2,630 self pairs,
251 subsamples) that costs ≈ 20 ms per evaluation, five times the evaluation itself,
because most of the work is small, data-dependent refinements that numpy can only do
as many short array operations. This loop does the cluster test and the sphere-level
refinement per interval without temporaries (benchmarks/bench_clearance.py measures
both). ``cache=True`` keeps the compiled code between processes; the first call in a
fresh environment compiles it (≈ 2 s, once).
"""

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _obstacle_distance(kind, R, t, size, x, y, z):
    dx, dy, dz = x - t[0], y - t[1], z - t[2]
    lx = R[0, 0] * dx + R[1, 0] * dy + R[2, 0] * dz
    ly = R[0, 1] * dx + R[1, 1] * dy + R[2, 1] * dz
    lz = R[0, 2] * dx + R[1, 2] * dy + R[2, 2] * dz
    if kind == 0:  # sphere
        return math.sqrt(lx * lx + ly * ly + lz * lz) - size[0]
    if kind == 1:  # box
        qx, qy, qz = abs(lx) - size[0], abs(ly) - size[1], abs(lz) - size[2]
        ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
        return math.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)
    qr, qz = math.sqrt(lx * lx + ly * ly) - size[0], abs(lz) - size[1]  # cylinder
    orr, oz = max(qr, 0.0), max(qz, 0.0)
    return math.sqrt(orr * orr + oz * oz) + min(max(qr, qz), 0.0)


@njit(cache=True)
def _bend(c):
    """Per centre: 2 · max second difference / 8 (the chord deviation δ, doubled)."""
    n, m = c.shape[0], c.shape[1]
    out = np.zeros(m)
    for j in range(m):
        worst = 0.0
        for k in range(1, n - 1):
            ax = c[k + 1, j, 0] - 2 * c[k, j, 0] + c[k - 1, j, 0]
            ay = c[k + 1, j, 1] - 2 * c[k, j, 1] + c[k - 1, j, 1]
            az = c[k + 1, j, 2] - 2 * c[k, j, 2] + c[k - 1, j, 2]
            worst = max(worst, math.sqrt(ax * ax + ay * ay + az * az))
        out[j] = 2.0 * worst / 8.0
    return out


@njit(cache=True)
def _half_step(c, k, j):
    ax = c[k + 1, j, 0] - c[k, j, 0]
    ay = c[k + 1, j, 1] - c[k, j, 1]
    az = c[k + 1, j, 2] - c[k, j, 2]
    return 0.5 * math.sqrt(ax * ax + ay * ay + az * az)


@njit(cache=True)
def _gap(c, k, i, j):
    ax = c[k, i, 0] - c[k, j, 0]
    ay = c[k, i, 1] - c[k, j, 1]
    az = c[k, i, 2] - c[k, j, 2]
    return math.sqrt(ax * ax + ay * ay + az * az)


#: The columns of ``interval_bounds``' ``active`` record: the term's kind (0 against an
#: obstacle, 1 the robot against itself), its points (0 spheres, 1 clusters' bounding
#: spheres), the point, the obstacle or the partner point, and the end of the interval
#: (0 its start, 1 its end) where the distance is the smaller.
ACTIVE_FIELDS = ("kind", "points", "point", "partner", "end")


@njit(cache=True)
def _note(active, k, kind, points, point, partner, at_end):
    active[k, 0], active[k, 1], active[k, 2] = kind, points, point
    active[k, 3], active[k, 4] = partner, 1 if at_end else 0


@njit(cache=True)
def place(R, p, body, local):
    """World positions (N, M, 3) of points ``local`` (M, 3) fixed on bodies ``body`` (M,),
    from the bodies' poses R (B, N, 3, 3), p (B, N, 3)."""
    n, m = R.shape[1], body.shape[0]
    out = np.empty((n, m, 3))
    for k in range(n):
        for j in range(m):
            b = body[j]
            for i in range(3):
                out[k, j, i] = (
                    p[b, k, i]
                    + R[b, k, i, 0] * local[j, 0]
                    + R[b, k, i, 1] * local[j, 1]
                    + R[b, k, i, 2] * local[j, 2]
                )
    return out


@njit(cache=True)
def interval_bounds(sc, radii, cc, cradii, members, member_start, kinds, Rs, ts, sizes,
                    sphere_checked, cluster_checked, cpairs, pair_start, spairs, margin,
                    self_margin, threshold, active):  # fmt: skip
    """The bound of ``SphereModel.interval_bounds`` (same arguments, as arrays): sphere
    centres sc (N, S, 3), cluster centres cc (N, C, 3), cluster members as
    members[member_start[c]:member_start[c + 1]], obstacles (kinds 0 sphere, 1 box,
    2 cylinder), self pairs per cluster pair as spairs[pair_start[p]:pair_start[p + 1]].

    ``active`` (N − 1, 5), or (0, 5) not to record: filled with each interval's minimising
    term (:data:`ACTIVE_FIELDS`), for its derivative (check/clearance_tangents.py)."""
    n = sc.shape[0]
    record = active.shape[0] > 0
    bound = np.full(n - 1, np.inf)
    s_bend, c_bend = _bend(sc), _bend(cc)
    # Each centre's slack per interval, once: |Δc| / 2 + δ.
    s_slack = np.empty((n - 1, sc.shape[1]))
    c_slack = np.empty((n - 1, cc.shape[1]))
    for k in range(n - 1):
        for j in range(sc.shape[1]):
            s_slack[k, j] = _half_step(sc, k, j) + s_bend[j]
        for j in range(cc.shape[1]):
            c_slack[k, j] = _half_step(cc, k, j) + c_bend[j]
    # Distances of the clusters to the obstacles, once per sample (not twice per interval).
    n_o, n_c = kinds.shape[0], cc.shape[1]
    cd = np.full((n, n_c, n_o), np.inf)
    for k in range(n):
        for c in range(n_c):
            for o in range(n_o):
                if cluster_checked[c, o]:
                    cd[k, c, o] = _obstacle_distance(
                        kinds[o], Rs[o], ts[o], sizes[o], cc[k, c, 0], cc[k, c, 1], cc[k, c, 2]
                    )
    sd = np.full((n, sc.shape[1], n_o), np.nan)  # spheres' distances, filled when needed
    for k in range(n - 1):
        best = np.inf
        for o in range(n_o):
            for c in range(n_c):
                if not cluster_checked[c, o]:
                    continue
                low = min(cd[k, c, o], cd[k + 1, c, o]) - cradii[c] - c_slack[k, c] - margin
                if low >= threshold:
                    if low < best:
                        best = low
                        if record:
                            _note(active, k, 0, 1, c, o, cd[k + 1, c, o] < cd[k, c, o])
                    continue
                for m in range(member_start[c], member_start[c + 1]):
                    s = members[m]
                    if not sphere_checked[s, o]:
                        continue
                    for kk in (k, k + 1):
                        if math.isnan(sd[kk, s, o]):
                            sd[kk, s, o] = _obstacle_distance(
                                kinds[o],
                                Rs[o],
                                ts[o],
                                sizes[o],
                                sc[kk, s, 0],
                                sc[kk, s, 1],
                                sc[kk, s, 2],
                            )
                    low = min(sd[k, s, o], sd[k + 1, s, o]) - radii[s] - s_slack[k, s] - margin
                    if low < best:
                        best = low
                        if record:
                            _note(active, k, 0, 0, s, o, sd[k + 1, s, o] < sd[k, s, o])
        for p in range(cpairs.shape[0]):
            a, b = cpairs[p, 0], cpairs[p, 1]
            g0, g1 = _gap(cc, k, a, b), _gap(cc, k + 1, a, b)
            slack = c_slack[k, a] + c_slack[k, b]
            low = min(g0, g1) - cradii[a] - cradii[b] - slack - self_margin
            if low >= threshold:
                if low < best:
                    best = low
                    if record:
                        _note(active, k, 1, 1, a, b, g1 < g0)
                continue
            for q in range(pair_start[p], pair_start[p + 1]):
                i, j = spairs[q, 0], spairs[q, 1]
                g0, g1 = _gap(sc, k, i, j), _gap(sc, k + 1, i, j)
                slack = s_slack[k, i] + s_slack[k, j]
                low = min(g0, g1) - radii[i] - radii[j] - slack - self_margin
                if low < best:
                    best = low
                    if record:
                        _note(active, k, 1, 0, i, j, g1 < g0)
        bound[k] = best
    return bound
