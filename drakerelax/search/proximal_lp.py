"""An LP solved as a strictly convex dense QP by DAQP (a dual active-set solver),
re-solved from its last active set as rows are added and bounds change: the same
interface as :class:`~drakerelax.search.warm_lp.WarmLP`, for minimax's epigraph LPs.

Why not HiGHS for these. The epigraph LPs are dense and narrow: ≈ 1,400 rows on 64
columns on case A. HiGHS's simplex works with a basis of one variable per row, so each
re-solve refactors ≈ 1,400 × 64 dense entries (≈ 6 ms on case A with no pivot at all)
and each pivot costs ≈ 250–450 µs; the LPs were half of a minimax run. A dual
active-set method works in the space of the 64 columns: a warm solve from the last
active set took ≈ 3 ms on case A's LPs, against ≈ 14 ms for HiGHS from its last basis
(benchmarks/README.md, "The LP").

The proximal term. min c·x + ½ Σ_k w (x_k / s_k)², with w = :data:`PROXIMAL` × the
objective's scale and s_k the column's half-width (its scale where unbounded): a QP with
a unique optimum, within ≈ n w / 2 of the LP's (DAQP needs a positive definite
Hessian; an LP has many optimal vertices, and which one a simplex returns is decided by
its pivots, i.e. by round-off). A solve DAQP cannot finish goes to HiGHS
(:class:`WarmLP`, from scratch), so no step is lost to it.
"""

import daqp
import numpy as np

from drakerelax.search.warm_lp import ITERATION_LIMIT, WarmLP, solve_time_limit

#: The proximal weight relative to the objective's scale: the QP's optimum is within
#: ≈ n / 2 × this (relative) of the LP's. Chosen on case A from 1e-7, 1e-6 and 1e-5 (five
#: runs with an input changed by 1e-9 ended within 0.43 %, 2.3 % and 0.26 %; at 1e-7 DAQP
#: cycled more often, at 1e-6 case C stalled at 0.209): benchmarks/README.md, "The LP".
PROXIMAL = 1e-5
#: DAQP's infinity.
_INF = 1e30
#: DAQP's constraint states: active, at its lower bound, an equality.
_ACTIVE, _LOWER, _EQUALITY = 1, 2, 5
#: Constraint violation DAQP accepts (its default 1e-6 is absolute: too loose for
#: the clearance rows, in metres).
PRIMAL_TOL = 1e-8


class ProximalLP:
    """min c·x subject to A x ≤ b and lo ≤ x ≤ hi, kept between solves (see the module
    docstring).

    Parameters
    ----------
    c : array-like, shape (n,)
    lo, hi : array-like, shape (n,)
        Column bounds (±inf where free; lo = hi fixes the column).
    scale : float
        The objective's scale (case A's epigraph LP: its max jerk), for the proximal
        weight, and the scale of the unbounded columns.
    iteration_limit : int

    Attributes
    ----------
    status : int or None
        DAQP's exit flag of the last solve (≥ 1: solved), or HiGHS's model status when it
        took the solve over.
    fallbacks : int
        Solves HiGHS took over.
    """

    def __init__(self, c, lo, hi, scale, iteration_limit=ITERATION_LIMIT):
        self.c = np.asarray(c, float)
        self.n = self.c.size
        self.scale = max(float(scale), 1e-300)
        self.iteration_limit = int(iteration_limit)
        self.set_bounds(lo, hi)
        self._blocks, self._b = [], []
        self._stacked_rows = None  # (A, b) stacked, until the next add_rows
        self.rows = 0
        #: Per row, the key it was added with (None: none), for :meth:`start_from`.
        self.keys = []
        self._sense = np.zeros(self.n, np.int32)  # the last active set: bounds, then rows
        self.status, self.fallbacks = None, 0

    def add_rows(self, A, b, keys=None):
        """Add the rows A x ≤ b (A dense, (r, n)); ``keys`` name them for a later LP's
        :meth:`start_from`."""
        A = np.asarray(A, float)
        if A.shape[0] == 0:
            return
        self.keys.extend([None] * A.shape[0] if keys is None else keys)
        self._blocks.append(A)
        self._b.append(np.asarray(b, float))
        self._stacked_rows = None
        self._sense = np.concatenate([self._sense, np.zeros(A.shape[0], np.int32)])
        self.rows += A.shape[0]

    def set_bounds(self, lo, hi):
        """New column bounds (the active set is kept)."""
        self.lo, self.hi = np.asarray(lo, float).copy(), np.asarray(hi, float).copy()

    def basis(self):
        """The last solve's active set: (the columns' states, {row key: state} of the
        keyed rows that are active), for :meth:`start_from` of another LP."""
        rows = self._sense[self.n :]
        active = np.flatnonzero((rows != 0) & (rows != _EQUALITY))
        keys = self.keys
        return self._sense[: self.n].copy(), {
            keys[r]: int(rows[r]) for r in active.tolist() if keys[r] is not None
        }

    def start_from(self, basis):
        """Start the next solve from another LP's :meth:`basis` (its active columns, and
        its active rows where this LP has a row of the same key): the SLP's next
        linearisation has mostly the same rows and its optimum mostly the same active
        set."""
        columns, rows = basis
        if len(columns) != self.n:
            return
        row_states = [rows.get(key, 0) for key in self.keys]
        self._sense = np.concatenate(
            [np.asarray(columns, np.int32), np.array(row_states, np.int32)]
        )

    def _stacked(self):
        """All rows as one contiguous A (m, n) and b (m,)."""
        if self._stacked_rows is None:
            if self._blocks:
                A = np.ascontiguousarray(np.vstack(self._blocks))
                self._stacked_rows = A, np.concatenate(self._b)
            else:
                self._stacked_rows = np.zeros((0, self.n)), np.zeros(0)
        return self._stacked_rows

    def solve(self):
        """The optimal x, or None when there is none (infeasible, or failed in both DAQP
        and HiGHS).

        Raises
        ------
        Stop
            When the run's time budget ends before or during the solve.
        """
        A, b = self._stacked()
        lo, hi = self.lo, self.hi
        fixed = lo == hi
        half = np.where(np.isfinite(hi - lo), 0.5 * (hi - lo), self.scale)
        half = np.where(fixed | (half <= 0), self.scale, half)
        weight = PROXIMAL * self.scale
        H = np.diag(weight / half**2)
        bupper = np.concatenate([np.minimum(hi, _INF), b])
        blower = np.concatenate([np.maximum(lo, -_INF), np.full(b.size, -_INF)])
        sense = self._sense.copy()
        sense[: self.n][fixed] = _EQUALITY
        sense[: self.n][~fixed & (sense[: self.n] == _EQUALITY)] = 0
        limit = solve_time_limit()
        settings = dict(
            iter_limit=self.iteration_limit,
            primal_tol=PRIMAL_TOL,
            eps_prox=0.0,
            time_limit=0.0 if not np.isfinite(limit) else float(limit),
        )
        cold = np.where(sense == _EQUALITY, _EQUALITY, 0).astype(np.int32)
        # From the last active set; from scratch when that fails (once: not again when
        # the start was already the cold one).
        starts = (sense, cold) if np.any(sense != cold) else (cold,)
        for start in starts:
            x, _, flag, info = daqp.solve(H, self.c, A, bupper, blower, start, **settings)
            self.status = flag
            if flag >= 1:
                lam = info["lam"]
                state = np.where(lam != 0, _ACTIVE, 0)
                state = np.where(lam < 0, state | _LOWER, state).astype(np.int32)
                state[: self.n][fixed] = _EQUALITY
                self._sense = state
                # Within the bounds exactly (DAQP keeps them to its tolerance): a fixed
                # column's step is 0, and the via-point it freezes is not re-solved.
                return np.clip(np.asarray(x, float), lo, hi)
        # DAQP found no solution (infeasible, cycling, its iteration or time limit):
        # HiGHS decides, from scratch.
        self.fallbacks += 1
        lp = WarmLP(self.c, lo, hi, self.iteration_limit)
        lp.add_rows(A, b)
        x = lp.solve()
        self.status = lp.status
        self._sense = np.zeros(self.n + self.rows, np.int32)
        return x
