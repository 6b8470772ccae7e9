"""``global`` with ``strategy: branches``: the paper's "multiplicity of IK solutions".

Every IK branch at via-point 0 (:func:`drakerelax.scenario.seed.seed_branches`: the
closed form's up to 8, else a seeded multi-start of Drake's IK) is chained over the
nominal path; each branch whose chain reaches every via-point within the joint limits
(any reaching one, when the run does not keep the limits) is optimised by ``minimax``
with an equal share of the budget, up to ``max_branches``; the best is kept. The
branches whose nominal chain breaks, or breaks a limit, are named in the notes.
"""

from drakerelax.scenario.seed import seed_branches
from drakerelax.search.core import budget_spent
from drakerelax.search.starts import LocalStart, budgeted, point_of, run_starts


def branch_starts(evaluator, require_feasible, max_branches):
    """``([(LocalStart, evaluation)], notes)``: the admitted branches' nominal paths."""
    branches = seed_branches(
        evaluator.robot,
        evaluator.volumes,
        evaluator.motion_law,
        evaluator.cost,
        evaluator.sample_rate_hz,
    )
    starts, left_out = [], []
    seed = evaluator.q_seed
    try:
        for branch in branches:
            if not branch.reaches or (require_feasible and not branch.feasible):
                left_out.append(branch.label)
                continue
            if len(starts) >= max_branches:
                left_out.append(f"{branch.label} (over max_branches)")
                continue
            evaluator.q_seed = branch.q0
            nominal = evaluator.initial()
            if nominal.feasibility.ok or not require_feasible:
                starts.append((LocalStart(point_of(nominal), q_seed=branch.q0), nominal))
    finally:
        evaluator.q_seed = seed
    note = f"global (branches): {len(starts)} of {len(branches)} IK branches optimised"
    if left_out:
        note += "; not optimised (chain breaks, or breaks a limit): " + ", ".join(left_out)
    return starts, note


def branches(evaluator, start, settings, run, local, law_nodes, executor, scenario):
    """See the module docstring; the best is in ``run``."""
    first = budget_spent(evaluator)
    starts, note = branch_starts(evaluator, run.require_feasible, settings.max_branches)
    run.notes.append(note)
    if not starts:
        return
    share = budgeted(
        local, settings.max_evaluations, evaluator, first, settings.max_evaluations // len(starts)
    )
    run_starts(evaluator, run, starts, share, law_nodes, executor, scenario)
