"""The derivatives of the search's clearance bound: each interval's excess over its margin
(:meth:`ClearanceCheck.search_check`) linearised in the configurations at the search's
subsample, for the exact Jacobian of :mod:`drakerelax.search.linear_model`.

An interval's bound (check/clearance.py's docstring) is a minimum over terms, one per
sphere (or cluster bounding sphere) and obstacle, or per pair of robot spheres,

    b = min(d_k, d_{k+1}) − r − |c_{k+1} − c_k| / 2 − δ − margin,

with d the signed distance of the centre c (to the obstacle's solid, or to the partner
centre; then each centre's slack is subtracted). The compiled bound records which term
attains it and at which end (``clearance_kernel.ACTIVE_FIELDS``), and that term is
differentiated:

    db = ∇d · dc_e − ½ ŵ · (dc_{k+1} − dc_k) − ¼ â · (dc_{m+1} − 2 dc_m + dc_{m−1})

∇d the distance's gradient at the nearer end e (sphere, box, cylinder; the unit
centre-to-centre vector for a pair, with the partner's terms negated), ŵ the unit
step of the centre, and the last term the derivative of δ = 2 · max_m |Δ²c_m| / 8, the
chord deviation taken from the largest second difference m of that centre over the whole
subsample. δ is 1 mm or less, but its derivative is not small (a second difference
moves with the path's curvature there) and costs three samples' Jacobians, so it is
kept: on the patient case it is 4 %, 11 % and 90 % of a row's largest entry (the
median over the rows, at the start and at two random interior points). Each dc is
the centre's positional Jacobian (the robot's serial chain from the world to the
sphere's body, :func:`drakerelax.robot.chain_kernel.position_jacobians`) times the
configuration's tangent at that sample, which the caller takes from the trajectory's
linearisation (:attr:`ClearanceTangents.rows`, :meth:`ClearanceTangents.compose`).

What is compiled: the bound with its active terms (:mod:`clearance_kernel`) and the
centre Jacobians (:mod:`drakerelax.robot.chain_kernel`), each centre once per sample;
the rest is a few numpy operations over all rows at once, and the rows' weights are a
sparse matrix (a row touches a few samples). On the patient case that is ≈ 6 ms per
linearisation, half of it the bound itself (measured, benchmarks/bench_clearance.py).

Where it differs from a difference quotient, and why: the bound is a minimum (over terms,
over the two ends, and δ a maximum over the subsample), a piecewise smooth function.
Its derivative here is that of the term active at the base, the one-sided limit on the
base's piece, like the jerk rows at the re-spline's knots. A difference step that makes
another term (another sphere, the other end of the interval, another second difference
for δ, or a cluster refined into its spheres) the minimum crosses a kink, and the
difference quotient there is no derivative of either piece.

In the LP (search/linear_model.py's ``CLEARANCE_BACKOFF``). The LP puts its step on the
boundary of the rows' linear model, and the bound bends away from its tangent there (a
minimum over the spheres and the two ends, the distance to a box's edge, the step's
norm): the true excess of the step is then a little negative and it is rejected, again
and again while the trust region collapses onto the margin. On the patient case the
search stalled so at 7.79 rad/s³ (7.76 with a 0.03 mm back-off). Of 12 rejected steps
there (measured), 8 kept the worst interval's active term, one sphere against the
table, short by 1e-8 to 8e-5 m where the model said 0: the bend; the other 4, the
larger steps, passed it to the next sphere (short by up to 2.3e-4 m): rows for more
terms per interval would take those, not the bend. A forward difference does not stall
there: its secant over the step sees the bend. So the LP asks the exact rows for
0.2 mm beyond the margin (0.233 rad/s³ with 0.1 or 0.2 mm, 0.297 with 0.5 mm; measured
2026-12-17). A row already within it only asks not to get worse, and a step is still
accepted on the true excess: the margin kept is the one asked for, the back-off only
shapes the steps.
"""

import numpy as np
from pydrake.multibody.tree import BodyIndex
from scipy.sparse import csr_matrix

from drakerelax.robot import chain_kernel
from drakerelax.robot.chain import position_steps, serial_chain


def obstacle_gradients(kind, R_WO, p_WO, size, x):
    """Gradients (m, 3) in the world of the signed distance to an obstacle's solid at the
    points x (m, 3): kind 0 sphere (radius size[0]), 1 box (half sizes), 2 cylinder
    (radius, half length, along its z), posed (R_WO, p_WO) -- the distances of
    ``clearance_kernel._obstacle_distance``. Inside a box or cylinder the nearest face's
    normal (the face the distance's maximum picks)."""
    local = (np.atleast_2d(x) - p_WO) @ R_WO
    sign = np.where(local >= 0.0, 1.0, -1.0)
    if kind == 0:
        g = local / np.linalg.norm(local, axis=1)[:, None]
    elif kind == 1:
        q = np.abs(local) - size[:3]
        outside = np.maximum(q, 0.0)
        norm = np.linalg.norm(outside, axis=1)[:, None]
        face = np.eye(3)[np.argmax(q, axis=1)]
        g = sign * np.where(norm > 0.0, outside / np.where(norm > 0.0, norm, 1.0), face)
    else:
        rho = np.hypot(local[:, 0], local[:, 1])
        radial = np.column_stack([local[:, :2] / np.where(rho > 0, rho, 1.0)[:, None],
                                  np.zeros(len(local))])  # fmt: skip
        axial = np.zeros_like(local)
        axial[:, 2] = sign[:, 2]
        qr, qz = rho - size[0], np.abs(local[:, 2]) - size[1]
        out_r, out_z = np.maximum(qr, 0.0), np.maximum(qz, 0.0)
        norm = np.hypot(out_r, out_z)
        g_out = (out_r[:, None] * radial + out_z[:, None] * axial) / np.where(norm > 0, norm, 1.0)[
            :, None
        ]
        g_in = np.where((qr > qz)[:, None], radial, axial)
        g = np.where((norm > 0.0)[:, None], g_out, g_in)
    return g @ R_WO.T


def _unit(v):
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(norm > 0.0, v / np.where(norm > 0.0, norm, 1.0), 0.0)


def point_steps(model, body, local):
    """The chain from the world to a point ``local`` (3,) fixed on ``model.bodies[body]``,
    encoded for :func:`chain_kernel.position_jacobians` (cached on the model)."""
    local = np.asarray(local, float)
    cache = model.__dict__.setdefault("_point_steps", {})
    key = (int(body), local.tobytes())
    if key not in cache:
        plant = model.robot.plant
        frame = plant.get_body(BodyIndex(model.bodies[body])).body_frame()
        cache[key] = position_steps(
            serial_chain(plant, frame) + [("F", np.eye(3), local, None, -1)]
        )
    return cache[key]


class ClearanceTangents:
    """The linearisation of the selected intervals' excess about one sampled path.

    Parameters
    ----------
    check : ClearanceCheck
    q : ndarray, shape (N, nq)
        The path's samples (the cost grid the search evaluates).
    intervals : ndarray of int, shape (R,)
        The intervals of the search's subsample whose rows are wanted.

    Attributes
    ----------
    rows : ndarray of int, shape (S · nq, 3)
        The (sample, joint, 0) rows whose tangents :meth:`compose` takes: every joint at
        each sample some active term depends on.
    excess : ndarray, shape (R,)
        The bound less its margin on the intervals, as the search evaluates it.
    terms : ndarray of int, shape (R, 5)
        The term that attains it (``clearance_kernel.ACTIVE_FIELDS``).
    """

    def __init__(self, check, q, intervals):
        model, intervals = check.model, np.asarray(intervals, np.int64)
        index = check.subsample(len(q))
        sc, cc = model.placed_centres(q[index])
        active = np.zeros((len(index) - 1, 5), np.int64)
        self.excess = model.bounds_of_centres(sc, cc, active=active)[intervals]
        term = active[intervals]
        self.terms = term  #: each interval's active term (clearance_kernel.ACTIVE_FIELDS)
        # Every point of the model: the spheres, then the clusters' bounding spheres.
        S = len(model.radii)
        centres = np.concatenate([sc, cc], axis=1)
        body = np.concatenate([model._body_of, model._cluster_body])
        local = np.concatenate([model._centre_B, model._cluster_centre])
        rows = np.arange(len(intervals))
        first = term[:, 2] + S * term[:, 1]
        partner = term[:, 3] + S * term[:, 1]
        at = intervals + term[:, 4]  # the nearer end of each interval
        is_self = term[:, 0] == 1
        entries = []  # (row, point, subsample, coefficient vector)
        obstacle_rows = np.flatnonzero(~is_self)
        a = model._arrays
        for o in np.unique(term[obstacle_rows, 3]):
            r = obstacle_rows[term[obstacle_rows, 3] == o]
            g = obstacle_gradients(a["kinds"][o], a["Rs"][o], a["ts"][o], a["sizes"][o],
                                   centres[at[r], first[r]])  # fmt: skip
            entries.append((r, first[r], at[r], g))
        r = np.flatnonzero(is_self)
        u = _unit(centres[at[r], first[r]] - centres[at[r], partner[r]])
        entries += [(r, first[r], at[r], u), (r, partner[r], at[r], -u)]
        # The slack of each centre the term subtracts: the half step and δ.
        slack_rows = np.concatenate([rows, r])
        slack_points = np.concatenate([first, partner[r]])
        k = intervals[slack_rows]
        w = _unit(centres[k + 1, slack_points] - centres[k, slack_points])
        entries += [
            (slack_rows, slack_points, k + 1, -0.5 * w),
            (slack_rows, slack_points, k, 0.5 * w),
        ]
        if len(index) > 2:
            second = centres[2:] - 2 * centres[1:-1] + centres[:-2]  # (K − 2, M, 3)
            m = np.argmax(np.linalg.norm(second, axis=2), axis=0)[slack_points] + 1
            bend = _unit(second[m - 1, slack_points])
            entries += [
                (slack_rows, slack_points, m + 1, -0.25 * bend),
                (slack_rows, slack_points, m, 0.5 * bend),
                (slack_rows, slack_points, m - 1, -0.25 * bend),
            ]
        row, point, sub, g = (np.concatenate(x) for x in zip(*entries))
        # The centres' Jacobians at the (point, sample) pairs the entries name, each once.
        nq = q.shape[1]
        pairs, pair = np.unique(point * len(index) + sub, return_inverse=True)
        jacobians = np.empty((pairs.size, 3, nq))
        for pt in np.unique(pairs // len(index)):
            mine = np.flatnonzero(pairs // len(index) == pt)
            X = np.ascontiguousarray(q[index[pairs[mine] % len(index)]])
            out, jac = np.empty((mine.size, 3)), np.empty((mine.size, 3, nq))
            chain_kernel.position_jacobians(*point_steps(model, body[pt], local[pt]), X, out, jac)
            jacobians[mine] = jac
        G = np.einsum("mi,mij->mj", g, jacobians[pair])
        slots, slot = np.unique(sub, return_inverse=True)
        columns = slot[:, None] * nq + np.arange(nq)
        #: (R, S · nq), sparse (a row holds a few samples' joints): each row's weights on
        #: the q tangents of :attr:`rows`.
        self.weights = csr_matrix(
            (G.ravel(), (np.repeat(row, nq), columns.ravel())),
            shape=(len(intervals), slots.size * nq),
        )
        self.rows = np.column_stack(
            [
                np.repeat(index[slots], nq),
                np.tile(np.arange(nq), slots.size),
                np.zeros(slots.size * nq, int),
            ]
        ).astype(np.int64)

    def compose(self, tangents):
        """The rows' Jacobian (R, n) from the tangents (n, S · nq) of :attr:`rows` along
        the n step directions."""
        return np.asarray(self.weights @ np.asarray(tangents).T)
