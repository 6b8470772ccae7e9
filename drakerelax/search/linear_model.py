"""The linearisation the SLP of :mod:`drakerelax.search.minimax` steps on: the jerk
samples and the near-active limit (and clearance) samples of one evaluation, and their
Jacobian with respect to the step variables (:class:`~drakerelax.search.parameter_sets.
StepSpace`).

Two Jacobians (``optimizer.minimax.jacobian``):

- ``analytic`` (the default), exact derivatives in forward mode: dq/du at each via-point
  by the implicit function theorem (:mod:`drakerelax.robot.ik_tangents`), pushed through
  the trajectory builder (:mod:`drakerelax.trajectory.tangents`); the law's node columns
  by the chain rule; the clearance rows from the covering spheres' centre Jacobians
  (:mod:`drakerelax.check.clearance_tangents`, asked for :data:`CLEARANCE_BACKOFF`
  beyond the margin). No evaluation is spent; ``core.JACOBIAN_EVALUATIONS`` says what one
  counts against ``max_evaluations``. A via-point whose tool Jacobian is singular has
  its coordinates frozen for the step (they replace the branch-jump test).
- ``finite_difference``, the reference: one forward difference per variable, one IK
  per path column, evaluated together (:meth:`Evaluator.evaluate_many`).
"""

import numpy as np

from drakerelax.check.clearance_tangents import ClearanceTangents
from drakerelax.errors import DrakeRelaxError, StopReason
from drakerelax.robot.ik_tangents import ik_tangents_many
from drakerelax.search.core import Stop
from drakerelax.trajectory.knot_ends import break_rows, knot_rows, off_grid_values
from drakerelax.trajectory.tangents import PathLinearisation, node_law_tangents

#: Clearance intervals whose excess over the margin is below this (m) get LP rows.
CLEARANCE_BAND = 0.05
#: Jerk values off the sample grid (neighbouring pieces, knots, law breaks) within this
#: fraction of the max get LP rows.
ACROSS_FRACTION = 0.4
#: What the LP asks of the exact clearance rows beyond the margin (m): see
#: :mod:`drakerelax.check.clearance_tangents` ("In the LP").
CLEARANCE_BACKOFF = 2e-4
_ORDER = {"q": 0, "qd": 1, "qdd": 2}


def limit_rows(evaluation, robot, fraction, clearance_floor=0.0):
    """(kind, flat index, lower, upper) of the limit samples near their bounds; the
    clearance rows' lower bound is ``clearance_floor`` (m over the margin)."""
    s = evaluation.samples
    span = robot.position_upper - robot.position_lower
    lower, upper = robot.position_lower, robot.position_upper
    near = [
        ("q", lower, upper, (s.q < lower + fraction * span) | (s.q > upper - fraction * span)),
        (
            "qd",
            -robot.velocity_limits,
            robot.velocity_limits,
            np.abs(s.qd) > (1 - fraction) * robot.velocity_limits,
        ),
        (
            "qdd",
            -robot.acceleration_limits,
            robot.acceleration_limits,
            np.abs(s.qdd) > (1 - fraction) * robot.acceleration_limits,
        ),
    ]
    rows = []
    for kind, low, high, mask in near:
        flat = np.flatnonzero(mask.ravel())
        joint = flat % s.q.shape[1]
        rows.append((kind, flat, low[joint], high[joint]))
    if evaluation.clearance is not None:
        # Clearance intervals within CLEARANCE_BAND of their margin: excess + J d ≥ 0.
        flat = np.flatnonzero(evaluation.clearance < CLEARANCE_BAND)
        low = np.full(flat.size, float(clearance_floor))
        rows.append(("clearance", flat, low, np.full(flat.size, np.inf)))
    return rows


def sample_values(evaluation, limits):
    """All jerk samples (flat) and the selected limit samples of an evaluation."""
    s = evaluation.samples

    def values(kind, flat):
        if kind == "clearance":
            return evaluation.clearance[flat]
        return getattr(s, kind).ravel()[flat]

    return s.qddd.ravel().copy(), [values(kind, flat) for kind, flat, _, _ in limits]


def peaks(values, mask):
    """Flat indices (into the (N, nq) grid) of the samples in ``mask`` that are local
    maxima in time of ``values``: neighbouring samples of one joint are nearly the same
    LP row, so the peaks carry the constraint at a fraction of the rows."""
    padded = np.pad(values, ((1, 1), (0, 0)), constant_values=-np.inf)
    peak = (values >= padded[:-2]) & (values >= padded[2:]) & mask
    return np.flatnonzero(peak.ravel())


class Model:
    """The linearisation at one evaluation: jerk and limit samples and their Jacobians
    (``J`` (rows, n) of the jerk samples, ``L`` one per limit kind, ``g`` the cost's
    gradient where known), and the variables ``frozen`` for the step."""

    def __init__(self, limits, j0, l0, J, L, g, frozen):
        self.limits, self.j0, self.l0, self.J, self.L, self.g = limits, j0, l0, J, L, g
        self.frozen = frozen
        #: (values (E,), Jacobian (E, n)) of the jerk samples on their neighbouring pieces
        #: near the max (trajectory.tangents.PathLinearisation.across_knots), or None.
        self.across = None
        #: (E, 3) (sample, joint, piece less the sample's own) of those, or None.
        self.across_rows = None


def _clearance_tangents(evaluator, base, limits):
    """The clearance rows' linearisation (check/clearance_tangents.py), or None when
    there are none."""
    flat = next((flat for kind, flat, _, _ in limits if kind == "clearance"), None)
    if flat is None or not flat.size:
        return None
    return ClearanceTangents(evaluator.clearance, base.samples.q, flat)


def _tangents(linear, space, law, via, dq, columns, rows, other, size):
    """The jerk samples' Jacobian J (size, n) and the rows' R (rows + other, n), one
    column per step variable (zero where frozen)."""
    if columns:
        jerk, out = linear.via_tangents(np.array(via), np.array(dq), rows, other)
        if columns == list(range(space.n)):  # every column a path one, in order: as they are
            return jerk.reshape(size, -1), out
    J = np.zeros((size, space.n))
    R = np.zeros((len(rows) + len(other), space.n))
    if columns:
        J[:, columns] = jerk.reshape(size, -1)
        R[:, columns] = out
    if space.n_law:
        dlaw = node_law_tangents(law, linear.row_t) * space.spacing
        jerk, out = linear.law_tangents(dlaw, rows, other)
        J[:, space.n_path :] = jerk.reshape(space.n_law, -1).T
        R[:, space.n_path :] = out.T
    return J, R


def analytic_model(
    evaluator, space, law, base, limit_fraction, across_fraction=None, keep_across=None
):
    """The exact linearisation at ``base`` (see the module docstring); ``keep_across``
    (sample, joint, ±1) rows on neighbouring pieces to include whatever their jerk.

    Raises
    ------
    DrakeRelaxError
        When the path cannot be linearised (a standing tool point, a singular system).
    """
    limits = limit_rows(base, evaluator.robot, limit_fraction, CLEARANCE_BACKOFF)
    j0, l0 = sample_values(base, limits)
    nq = base.samples.q.shape[1]
    rows = [
        np.column_stack([flat // nq, flat % nq, np.full(flat.size, _ORDER[kind])])
        for kind, flat, _, _ in limits
        if kind != "clearance"
    ]
    rows = np.vstack(rows) if rows else np.zeros((0, 3), int)
    clearance = _clearance_tangents(evaluator, base, limits)
    if clearance is not None:
        rows = np.vstack([rows, clearance.rows])  # the q tangents its rows are made of
    # The law's values on the grid, as the evaluator sampled the base with (its cache).
    t, law_grid = evaluator.law_grid(base.trajectory.motion_law)
    if not np.array_equal(t, base.samples.t):
        law_grid = None  # a base sampled elsewhere: the linearisation computes its own
    linear = PathLinearisation(
        evaluator.robot,
        base.q,
        base.trajectory.motion_law,
        base.samples.t,
        evaluator.sample_rate_hz,
        evaluator.resolution,
        path=base.trajectory._path,
        law_grid=law_grid,
    )
    frozen = np.zeros(space.n, bool)
    via, dq, columns = [], [], []
    by_volume = {}
    for k, (i, j, span, _) in enumerate(space.coords):
        by_volume.setdefault(i, []).append((k, j, span))
    moved = list(by_volume)
    all_tangents = ik_tangents_many(
        evaluator.robot,
        [evaluator.volumes[i] for i in moved],
        [base.u[i] for i in moved],
        [base.q[i] for i in moved],
        [[j for _, j, _ in by_volume[i]] for i in moved],
    )
    for i, tangents in zip(moved, all_tangents):
        members = by_volume[i]
        for m, (k, _, span) in enumerate(members):
            if tangents is None:
                frozen[k] = True  # singular: no derivative, keep the via-point still
                continue
            via.append(i)
            dq.append(tangents[m] * span)
            columns.append(k)
    level = (1 - (across_fraction or ACROSS_FRACTION)) * np.max(np.abs(j0))
    other, across = linear.across_knots(level, keep_across)
    # And the jerk at the knots' times and on both sides of the law's breaks, which the
    # grid does not see (trajectory/knot_ends.py): bounded with the samples' neighbours.
    knot_rows_, knot_values = knot_rows(linear, level, keep_across)
    break_rows_, break_values = break_rows(linear, level, keep_across)
    other = np.vstack([other, knot_rows_, break_rows_])
    across = np.concatenate([across, knot_values, break_values])
    J, R = _tangents(linear, space, law, via, dq, columns, rows, other, j0.size)
    L, first = [], 0
    for kind, flat, _, _ in limits:
        if kind == "clearance":
            count = 0 if clearance is None else clearance.rows.shape[0]
            L.append(
                np.zeros((0, space.n))
                if clearance is None
                else clearance.compose(R[first : first + count].T)
            )
            first += count
            continue
        L.append(R[first : first + flat.size])
        first += flat.size
    evaluator.jacobians += 1
    model = Model(limits, j0, l0, J, L, None, frozen)
    model.across = (across, R[first:])
    # (sample, joint, shift) of each: its piece less the sample's own (±1; at a knot's
    # time -1 or 0).
    model.across_rows = np.column_stack(
        [other[:, 0], other[:, 1], other[:, 3] - linear.own_piece(other[:, 0])]
    )
    return model


def finite_difference_model(search, base):
    """Values at ``base`` and their forward differences, one column per variable.

    ``search`` is the running SLP (its evaluator, run, settings, space, law, FD step and
    evaluation budget). The path columns are evaluated together
    (``Evaluator.evaluate_many``, a chunk at a time, each trial reduced to its values at
    once: keeping 63 whole evaluations, ≈ 1 MB each, cost 10,000 page faults and 40 % of
    a case-A Jacobian): first every column's first FD sign, then, in a second pass, the
    other sign of the columns whose first one failed. The evaluation budget is spent as
    if one by one."""
    space, settings, evaluator = search.space, search.settings, search.evaluator
    limits = limit_rows(base, evaluator.robot, settings.limit_fraction)
    j0, l0 = sample_values(base, limits)
    # Built by rows (one contiguous row per variable), used as its transpose J.
    JT = np.zeros((space.n, j0.size))
    L = [np.zeros((v.size, space.n)) for v in l0]
    g = np.zeros(space.n)
    frozen = np.zeros(space.n, bool)
    # The jerk off the grid near the max (trajectory/knot_ends.py), differenced too.
    every = off_grid_values(base.trajectory)
    chosen = np.flatnonzero(np.abs(every) >= (1 - ACROSS_FRACTION) * np.max(np.abs(j0)))
    off0 = every[chosen]

    def off_grid(trial):
        return off_grid_values(trial.trajectory, chosen)

    fd_step = search.fd_step
    signs = {k: list(space.fd_signs(base.u, k, fd_step)) for k in range(space.n)}
    columns, pending = {}, [k for k in range(space.n) if signs[k]]
    while pending:
        search.run.check_time()
        # The room left in minimax's unit (an exact Jacobian spent before counts as 8).
        room = max(settings.max_evaluations - search.used(), 0)
        batch, rest = pending[:room], pending[room:]
        trials = {}
        path = []
        for k in batch:
            h = signs[k].pop(0)
            d = np.zeros(space.n)
            d[k] = h
            try:
                u, law_k = space.apply(base.u, search.law, d)
            except DrakeRelaxError:
                continue
            if k < space.n_path:
                path.append((k, u))
            else:
                try:
                    trial = evaluator.evaluate_motion_law(law_k, base)
                except DrakeRelaxError:
                    continue
                trials[k] = (sample_values(trial, limits), trial.cost, h, off_grid(trial))
        chunk = evaluator.chunk
        for first in range(0, len(path), chunk):
            part = path[first : first + chunk]
            search.run.check_time()  # a budget ends within a chunk of the Jacobian
            evaluated = evaluator.evaluate_many(
                [u for _, u in part], base=base, return_exceptions=True
            )
            for (k, u), trial in zip(part, evaluated):
                if isinstance(trial, DrakeRelaxError):
                    continue  # unreachable, or a degenerate path
                i = space.coords[k][0]
                if np.max(np.abs(trial.q[i] - base.q[i])) > settings.branch_tol:
                    continue  # the IK jumped branch: not a derivative
                step = space.step_of(k, base.u, u)
                trials[k] = (sample_values(trial, limits), trial.cost, step, off_grid(trial))
        for k in batch:
            if k in trials and abs(trials[k][2]) > 1e-3 * fd_step:
                columns[k] = trials[k]
        if rest:
            raise Stop(StopReason.EVALUATIONS)
        pending = [k for k in batch if k not in columns and signs[k]]
    G = np.zeros((off0.size, space.n))
    for k in range(space.n):
        if k not in columns:
            frozen[k] = True  # a zero column: keep the coordinate still this step
            continue
        (jt, lt), cost, step, off = columns[k]
        JT[k] = (jt - j0) / step
        for m in range(len(L)):
            L[m][:, k] = (lt[m] - l0[m]) / step
        g[k] = (cost - base.cost) / step
        G[:, k] = (off - off0) / step
    model = Model(limits, j0, l0, JT.T, L, g, frozen)
    model.across = (off0, G)
    return model
