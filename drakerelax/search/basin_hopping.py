"""``global`` with ``strategy: basin_hopping``: perturb the best path, run ``minimax`` from
there, polish each new best.

``minimax`` ends in the local optimum of its start; on the C-arm cases another one a few
percent of each range away is often much cheaper (the wrist's near-singular passage can
be taken several ways). Each hop draws, for every coordinate, a perturbation uniform in
± f of its range, with f uniform in [``hop_min``, ``hop_max``] per hop, adds it to the
best path's parameters and projects them into the volumes (and, with a jointly
optimised law, moves the law's interior nodes by f of their spacing, kept monotone). A
hop whose IK fails or that breaks a limit the run keeps is redrawn with f halved (up to
``redraws`` times, counted in the notes). From the hop, ``minimax`` runs with at most
``hop_evaluations`` evaluations; a result below the best becomes the best and is
polished by a second ``minimax`` run from it (a fresh linearisation and trust region).
The hops go on until ``max_evaluations`` (over all local runs) or the time budget ends.
On an executor, ``hop_batch`` hops (default 4) are drawn around the best and run at
once per round.
"""

import numpy as np

from drakerelax.motion import Nodes
from drakerelax.search.core import RELATIVE_GAIN, budget_spent
from drakerelax.search.starts import (
    LocalStart,
    admit_or_redraw,
    budgeted,
    local_run,
    point_of,
    run_starts,
)


def hop(point, volumes, fraction, rng, law_values=None):
    """The parameters of ``point`` perturbed by up to ``fraction`` of each range (and its
    law's interior nodes by up to ``fraction`` of their spacing, kept monotone)."""
    u = []
    for u_i, volume in zip(point.u, volumes):
        span = volume.upper - volume.lower
        u.append(volume.project(u_i + fraction * span * rng.uniform(-1.0, 1.0, u_i.size)))
    values = None
    if law_values is not None:
        values = np.array(law_values, float)
        spacing = 1.0 / (values.size - 1)
        interior = values[1:-1] + fraction * spacing * rng.uniform(-1.0, 1.0, values.size - 2)
        values[1:-1] = np.maximum.accumulate(np.clip(interior, 0.0, 1.0))
    return type(point)(u=u, q=point.q, law_values=values, source="a basin hop")


#: Rounds in a row whose every hop fails (after its redraws) end the search.
EMPTY_ROUNDS = 10


def basin_hopping(evaluator, start, settings, run, local, law_nodes, executor, scenario):
    """See the module docstring; the best is in ``run``."""
    rng = np.random.default_rng(settings.seed)
    first = budget_spent(evaluator)
    total = settings.max_evaluations
    best = local_run(
        evaluator, start, budgeted(local, total, evaluator, first, total), law_nodes, run
    )
    run.offer(best)
    run.end_iteration()
    best = run.best
    batch = settings.hop_batch or (4 if executor is not None else 1)
    redrawn = dropped = hops = polished = empty = 0
    while True:
        base = point_of(best)
        law = best.trajectory.motion_law if law_nodes else None
        fractions = rng.uniform(settings.hop_min, settings.hop_max, batch)
        starts = []
        for fraction in fractions:
            draw = _drawer(base, evaluator.volumes, fraction, rng, _values(law))
            start_k, origin, used = admit_or_redraw(
                evaluator, draw, settings.redraws, run.require_feasible
            )
            redrawn += used
            if origin is None:
                dropped += 1
                continue
            starts.append((start_k, origin))
        hops += len(starts)
        empty = 0 if starts else empty + 1
        if empty >= EMPTY_ROUNDS:  # an unreachable hop costs no evaluation: stop here
            _note(run, hops, redrawn, dropped, polished)
            run.notes.append(f"global (basin_hopping): {EMPTY_ROUNDS} rounds without a hop")
            return
        share = budgeted(local, total, evaluator, first, settings.hop_evaluations)
        try:
            bests = run_starts(evaluator, run, starts, share, law_nodes, executor, scenario)
        finally:
            _note(run, hops, redrawn, dropped, polished)
        found = min(bests, key=lambda e: e.cost, default=None)
        if found is not None and found.cost < best.cost * (1.0 - RELATIVE_GAIN):
            polish = budgeted(local, total, evaluator, first, local.max_evaluations)
            evaluator.motion_law = found.trajectory.motion_law
            try:
                best = local_run(evaluator, found, polish, law_nodes, run)
            finally:
                polished += 1
                _note(run, hops, redrawn, dropped, polished)
            run.offer(best)
            run.end_iteration()
            best = run.best


def _drawer(base, volumes, fraction, rng, law_values):
    """``draw(k)``: a hop of ``fraction`` / 2^k around ``base`` (the k-th redraw is closer)."""

    def draw(k):
        return LocalStart(hop(base, volumes, fraction / 2**k, rng, law_values))

    return draw


def _values(law):
    return law.values if isinstance(law, Nodes) else None


def _note(run, hops, redrawn, dropped, polished):
    """One line in the notes on the hops so far (replaced as they go on)."""
    line = (
        f"global (basin_hopping): {hops} hops, {polished} new bests polished; "
        f"{redrawn} hops redrawn closer (unreachable or breaking a limit), {dropped} dropped "
        "after every redraw"
    )
    run.notes[:] = [n for n in run.notes if not n.startswith("global (basin_hopping)")] + [line]
