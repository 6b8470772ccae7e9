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
"""

import numpy as np
from highspy import HighsModelStatus, _Highs


class WarmLP:
    """min c·x subject to A x ≤ b and lo ≤ x ≤ hi, kept between solves.

    Parameters
    ----------
    c : array-like, shape (n,)
    lo, hi : array-like, shape (n,)
        Column bounds (±inf where free).
    """

    def __init__(self, c, lo, hi):
        self._highs = _Highs()
        # Before anything else: with output on, HiGHS logs its header and every solve.
        self._highs.setOptionValue("output_flag", False)
        self._highs.setOptionValue("threads", 1)
        # Presolve costs more than it removes from these small dense LPs (64 columns):
        # off, the cold solves of case A took half the time (0.75 s against 1.59 s).
        self._highs.setOptionValue("presolve", "off")
        self.n = len(c)
        self._columns = np.arange(self.n, dtype=np.int32)
        self._highs.addVars(self.n, np.asarray(lo, float), np.asarray(hi, float))
        self._highs.changeColsCost(self.n, self._columns, np.asarray(c, float))
        self.rows = 0

    def add_rows(self, A, b):
        """Add the rows A x ≤ b (A dense, (r, n))."""
        A = np.asarray(A, float)
        if A.shape[0] == 0:
            return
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

    def set_bounds(self, lo, hi):
        """New column bounds (the basis is kept)."""
        self._highs.changeColsBounds(
            self.n, self._columns, np.asarray(lo, float), np.asarray(hi, float)
        )

    def solve(self):
        """The optimal x, or None when HiGHS finds none (infeasible, unbounded, failed)."""
        self._highs.run()
        if self._highs.getModelStatus() != HighsModelStatus.kOptimal:
            return None
        return np.array(self._highs.getSolution().col_value)
