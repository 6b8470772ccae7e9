"""An LP that is re-solved from its last basis: rows added and bounds changed between
solves (HiGHS, through highspy).

The SLP's epigraph LPs come in families: constraint generation adds rows to one LP
until no jerk peak is missing, and a rejected step solves the same LP again in a
smaller trust region. Solved from scratch, as ``scipy.optimize.linprog`` does every
time, one such LP (≈ 1,700 rows, 64 columns on case A) costs ≈ 40 ms and the LPs were
two thirds of a case-A minimax run; HiGHS's dual simplex started from the previous
basis needs a few pivots instead (benchmarks/bench_search.py).

``highspy._Highs`` is the solver class without highspy's callback layer, whose set-up
prints HiGHS's banner on standard output before any option can be set.

Every solve is bounded: by the time left of the run in progress
(:func:`drakerelax.search.core.time_left`; HiGHS stops there and :class:`Stop` ends the
run) and by :data:`ITERATION_LIMIT` simplex iterations (the LP counts as unsolved).
Warm-started, HiGHS once sat 17 minutes in one LP past a 360 s budget.
"""

import numpy as np
import scipy.optimize
from highspy import HighsBasis, HighsBasisStatus, HighsModelStatus, _Highs

from drakerelax.errors import StopReason
from drakerelax.search.core import Stop, time_left

#: Simplex iterations of one solve at most: the SLP's LPs (≈ 1,700 rows, 64 columns)
#: take hundreds; one that needs more is degenerate or cycling, not worth the wait.
ITERATION_LIMIT = 50_000


def solve_time_limit():
    """Seconds an LP solve may take now (inf without a budget); Stop when none is left."""
    left = time_left()
    if left is None:
        return np.inf
    if left <= 0:
        raise Stop(StopReason.TIME_BUDGET)
    return left


def linprog(c, **kwargs):
    """``scipy.optimize.linprog`` (HiGHS) within the time left and
    :data:`ITERATION_LIMIT`; a solve stopped by the time budget raises :class:`Stop`."""
    options = dict(kwargs.pop("options", None) or {})
    limit = solve_time_limit()
    if np.isfinite(limit):
        options["time_limit"] = limit
    options.setdefault("maxiter", ITERATION_LIMIT)
    res = scipy.optimize.linprog(c, options=options, **kwargs)
    if res.status == 1 and time_left() is not None and time_left() <= 0:
        raise Stop(StopReason.TIME_BUDGET)
    return res


class WarmLP:
    """min c·x subject to A x ≤ b and lo ≤ x ≤ hi, kept between solves.

    Parameters
    ----------
    c : array-like, shape (n,)
    lo, hi : array-like, shape (n,)
        Column bounds (±inf where free).
    iteration_limit : int
        Simplex iterations of one solve at most.

    Attributes
    ----------
    status : HighsModelStatus or None
        Of the last solve (``kIterationLimit``, ``kTimeLimit`` when it was stopped).
    """

    def __init__(self, c, lo, hi, iteration_limit=ITERATION_LIMIT):
        self._highs = _Highs()
        # Before anything else: with output on, HiGHS logs its header and every solve.
        self._highs.setOptionValue("output_flag", False)
        self._highs.setOptionValue("threads", 1)
        # Presolve costs more than it removes from these small dense LPs (64 columns):
        # off, the cold solves of case A took half the time (0.75 s against 1.59 s).
        self._highs.setOptionValue("presolve", "off")
        self._highs.setOptionValue("simplex_iteration_limit", int(iteration_limit))
        self.status = None
        self.n = len(c)
        self._columns = np.arange(self.n, dtype=np.int32)
        self._highs.addVars(self.n, np.asarray(lo, float), np.asarray(hi, float))
        self._highs.changeColsCost(self.n, self._columns, np.asarray(c, float))
        self.rows = 0
        #: Per row, the key it was added with (None: none), for :meth:`start_from`.
        self.keys = []

    def add_rows(self, A, b, keys=None):
        """Add the rows A x ≤ b (A dense, (r, n)); ``keys`` name them for a later LP's
        :meth:`start_from` (hashable, one per row)."""
        A = np.asarray(A, float)
        if A.shape[0] == 0:
            return
        self.keys.extend([None] * A.shape[0] if keys is None else keys)
        nonzero = A != 0
        starts = np.concatenate([[0], np.cumsum(nonzero.sum(axis=1))[:-1]]).astype(np.int32)
        columns = np.nonzero(nonzero)[1].astype(np.int32)
        self._highs.addRows(
            A.shape[0],
            np.full(A.shape[0], -np.inf),
            np.asarray(b, float),
            columns.size,
            starts,
            columns,
            A[nonzero],
        )
        self.rows += A.shape[0]

    def basis(self):
        """The last solve's basis: (column statuses, {row key: status} of the keyed rows
        at a bound), for :meth:`start_from` of another LP."""
        basis = self._highs.getBasis()
        rows = {
            key: status
            for key, status in zip(self.keys, basis.row_status)
            if key is not None and status != HighsBasisStatus.kBasic
        }
        return list(basis.col_status), rows

    def start_from(self, basis):
        """Start the next solve from another LP's :meth:`basis`: its column statuses,
        and its rows at a bound where this LP has a row of the same key (the others
        basic, i.e. inactive).

        The SLP's next linearisation has mostly the same rows (the same jerk samples,
        the same polygon sides) with new coefficients, and its optimum mostly the same
        active set: from the last basis, dual simplex needs a few pivots where a cold
        start needs hundreds. The count of basic variables need not match (rows come
        and go): HiGHS completes such an "alien" basis itself."""
        columns, rows = basis
        if len(columns) != self.n:
            return
        start = HighsBasis()
        start.col_status = columns
        start.row_status = [rows.get(key, HighsBasisStatus.kBasic) for key in self.keys]
        start.alien = True
        start.valid = True
        self._highs.setBasis(start)

    def set_bounds(self, lo, hi):
        """New column bounds (the basis is kept)."""
        self._highs.changeColsBounds(
            self.n, self._columns, np.asarray(lo, float), np.asarray(hi, float)
        )

    def solve(self):
        """The optimal x, or None when HiGHS finds none (infeasible, unbounded, failed,
        or stopped by the iteration limit).

        Raises
        ------
        Stop
            When the run's time budget ends before or during the solve.
        """
        self._highs.setOptionValue("time_limit", float(solve_time_limit()))
        self._highs.run()
        self.status = self._highs.getModelStatus()
        if self.status == HighsModelStatus.kTimeLimit:
            raise Stop(StopReason.TIME_BUDGET)
        if self.status != HighsModelStatus.kOptimal:
            return None
        return np.array(self._highs.getSolution().col_value)
