"""Checks of the optimiser settings (``optimizer.*``): ranges and names, each error one
line naming the key."""

import dataclasses
import math

from drakerelax.errors import ScenarioError
from drakerelax.limits import MAX_LAW_NODES

#: Rubber-band step rules: halve every step after a sweep without gain, or each
#: coordinate's own step when its moves stopped paying.
STEP_RULES = ("sweep", "per_coordinate")
#: Strategies of the ``global`` method.
GLOBAL_STRATEGIES = ("basin_hopping", "branches", "restarts", "cma")
#: Jacobians of ``minimax`` (search/linear_model.py).
MINIMAX_JACOBIANS = ("analytic", "finite_difference")
MINIMAX_LP_SOLVERS = ("daqp", "highs")

#: Settings that may be zero; every other number of minimax/global must be positive.
_MAY_BE_ZERO = {
    "restarts",
    "seed",
    "cma_population",
    "iterations",
    "recoveries",
    "redraws",
    "hop_batch",
}


def _check_positive_fields(settings, where):
    for f in dataclasses.fields(settings):
        value = getattr(settings, f.name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        ok = value >= 0 if f.name in _MAY_BE_ZERO else value > 0
        if not (math.isfinite(value) and ok):
            bound = "≥ 0" if f.name in _MAY_BE_ZERO else "positive"
            raise ScenarioError(f"{where}.{f.name}: must be {bound}, got {value}")


def check_optimizer(o):
    """Raise ScenarioError naming the key of the first bad optimiser setting."""
    if o.iterations < 0:
        raise ScenarioError(f"optimizer.iterations: must be ≥ 0, got {o.iterations}")
    if not 0 < o.initial_step <= 1:
        raise ScenarioError(f"optimizer.initial_step: must be in (0, 1], got {o.initial_step}")
    if not o.min_step > 0:
        raise ScenarioError(f"optimizer.min_step: must be positive, got {o.min_step}")
    if o.time_budget_s is not None and not o.time_budget_s > 0:
        raise ScenarioError(f"optimizer.time_budget_s: must be positive, got {o.time_budget_s}")
    if o.step_rule not in STEP_RULES:
        raise ScenarioError(
            f"optimizer.step_rule: unknown rule '{o.step_rule}' (known: {', '.join(STEP_RULES)})"
        )
    m = o.motion_law
    if m is not None:
        if not 3 <= m.nodes <= MAX_LAW_NODES:
            raise ScenarioError(
                f"optimizer.motion_law.nodes: must be from 3 to {MAX_LAW_NODES:,}, got {m.nodes}"
            )
        if m.iterations < 0:
            raise ScenarioError("optimizer.motion_law.iterations: must be ≥ 0")
        if not 0 < m.initial_step <= 1:
            raise ScenarioError("optimizer.motion_law.initial_step: must be in (0, 1]")
    if o.minimax is not None:
        _check_positive_fields(o.minimax, "optimizer.minimax")
        if not 0 < o.minimax.active_fraction <= 1:
            raise ScenarioError("optimizer.minimax.active_fraction: must be in (0, 1]")
        if o.minimax.jacobian not in MINIMAX_JACOBIANS:
            raise ScenarioError(
                f"optimizer.minimax.jacobian: unknown Jacobian '{o.minimax.jacobian}' "
                f"(known: {', '.join(MINIMAX_JACOBIANS)})"
            )
        if o.minimax.lp_solver not in MINIMAX_LP_SOLVERS:
            raise ScenarioError(
                f"optimizer.minimax.lp_solver: unknown LP solver '{o.minimax.lp_solver}' "
                f"(known: {', '.join(MINIMAX_LP_SOLVERS)})"
            )
    g = o.global_search
    if g is not None:
        _check_positive_fields(g, "optimizer.global_search")
        if g.strategy not in GLOBAL_STRATEGIES:
            raise ScenarioError(
                f"optimizer.global_search.strategy: unknown strategy "
                f"'{g.strategy}' (known: {', '.join(GLOBAL_STRATEGIES)})"
            )
        if not 0 < g.shrink <= 1:
            raise ScenarioError("optimizer.global_search.shrink: must be in (0, 1]")
        if not 0 < g.hop_min <= g.hop_max <= 1:
            raise ScenarioError(
                "optimizer.global_search.hop_min, hop_max: need 0 < hop_min ≤ hop_max ≤ 1"
            )
