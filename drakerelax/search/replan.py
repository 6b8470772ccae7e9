"""``replan``: continue a result after a change of its scenario, within a time budget.

The paper names its method's limit: *"It cannot be applied in real time."* After a small
change of the task -- the patient moved, a tolerance tightened, the duration changed --
the previous result is a good start for the changed scenario: its parameters projected
into the changed volumes, its IK solutions as warm starts
(:mod:`drakerelax.search.warm_start`), a few ``minimax`` iterations finish it. The
budget holds: every LP solve is bounded by the time left (:mod:`~drakerelax.search.warm_lp`),
the run stops within one evaluation (a chunk of a Jacobian) of it, and the search ends
early enough for the result's own checks (timed on the start's); the speed envelopes
(toppra) are left out unless asked for. With obstacles, the final clearance proof on
every sample is not part of that reserve.
"""

from drakerelax.search.driver import optimize

#: Default wall-time budget of a replan (s), set-up of the evaluator included.
REPLAN_BUDGET_S = 2.0


def replan(
    scenario,
    previous,
    *,
    time_budget_s=REPLAN_BUDGET_S,
    method="minimax",
    speed_envelopes=False,
    **settings,
):
    """Continue ``previous`` under ``scenario`` (changed, of the same shape).

    Parameters
    ----------
    scenario : Scenario
        The changed scenario (its robot model built: loading it is not part of the budget).
    previous : Result or str or Path
        The result to continue, or a result folder (its ``parameters.json``).
    time_budget_s : float
        Wall-time budget of the whole replan (None: no budget).
    method : str
        The search method that continues it (``minimax`` by default).
    speed_envelopes : bool
        Also the speed envelopes (toppra) of the result; off by default, they take about
        as long as a short replan (and are not part of its budget when on).
    **settings
        As for :func:`~drakerelax.search.driver.optimize` (``max_evaluations``, ...).

    Returns
    -------
    Result
        Never worse than the projected previous path under the changed scenario; its
        ``initial_cost`` is that path's cost.
    """
    return optimize(
        scenario,
        method,
        start=previous,
        time_budget_s=time_budget_s,
        speed_envelopes=speed_envelopes,
        reserve_finish=True,
        **settings,
    )
