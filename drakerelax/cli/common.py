"""What the subcommands share: progress lines, the violation and envelope lines, the
``--out`` folder check, and the help text of a scenario argument.

Nothing heavy is imported here: ``drakerelax --help`` and an argument error import no
Drake (each subcommand imports what it runs when it runs).
"""

import sys

SCENARIO_HELP = "scenario YAML file, bundled name (carm_case_a) or package:// URL"


def progress_bar(total, label, quiet=False):
    """A tqdm bar on a terminal; without one, one line per iteration on stderr (a log
    or a CI job shows progress as it happens); nothing with ``quiet``."""
    if quiet:
        return None, lambda: None
    if not sys.stderr.isatty():
        of = f"/{total}" if total is not None else ""

        def line(done, cost):
            print(f"{label}: iteration {done}{of}, cost {cost:.4g}", file=sys.stderr, flush=True)

        return line, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, desc=label, unit="it", leave=False)

    def update(done, cost):
        bar.n = done
        bar.set_postfix(cost=f"{cost:.4g}")
        bar.refresh()

    return update, bar.close


def run_search(
    scenario, iterations, label, time_budget_s=None, method=None, quiet=False, **options
):
    """``optimize`` with a progress bar; ``options``: its other keyword arguments
    (``start``, a method's settings)."""
    from drakerelax.search import optimize

    total = iterations if iterations is not None else None
    update, close = progress_bar(total, label, quiet)
    try:
        return optimize(
            scenario,
            method,
            iterations=iterations,
            time_budget_s=time_budget_s,
            progress=update,
            **options,
        )
    finally:
        close()


def print_violations(result, stream):
    for violation in result.feasibility.violations[:20]:
        print(f"  violation: {violation}", file=stream)
    if len(result.feasibility.violations) > 20:
        print(f"  ... {len(result.feasibility.violations) - 20} more", file=stream)


def envelope_line(result):
    """One line on the speed envelope of the final (and initial) path."""
    e, e0 = result.envelope, result.initial_envelope
    if e is None:
        return "speed envelope: not available (no finite joint limits, or toppra failed)"
    initial = (
        f"; initial path: {e0.min_duration_s:.3f} s, margin {e0.margin:.3f}"
        if e0 is not None
        else ""
    )
    return (
        f"speed envelope (toppra): shortest traversal {e.min_duration_s:.3f} s "
        f"(T = {result.duration_s:g} s); margin {e.margin:.3f} at t = {e.law.time_s:.2f} s, "
        f"{e.law.limit}{initial}"
    )


def check_out_folder(out):
    """``--out`` must be a folder (or not exist yet), not a symlink, file, device or FIFO:
    checked before anything runs (:func:`drakerelax.io.targets.check_output_folder`)."""
    from drakerelax.io.targets import check_output_folder

    check_output_folder(out)


#: The ``--strict`` flag of optimize and check.
STRICT_HELP = (
    "a joint bound that no joint has (acceleration limits, which no URDF carries) is an "
    "error instead of a note (as feasibility.require in the file)"
)


def print_unchecked(scenario, stream):
    """One stderr line per joint bound the result will not be checked against."""
    from drakerelax.check.limits import unchecked_note

    for kind in scenario.unchecked:
        print(f"{scenario.name}: {unchecked_note(kind)}", file=stream)
