"""The paper's C-arm case study (§4.2) on the bundled robot: run it, tabulate it.

Used by ``drakerelax demo`` and by the notebooks, so that both show the same figures.
"""

import dataclasses

from drakerelax.scenario import bundled_scenario, load_scenario
from drakerelax.search import optimize

#: The paper's figures (§4.2), rad/s³, on its own (unpublished) geometry:
#: initial cost and cost after 10 iterations.
PAPER_FIGURES = {"A": (123.0, 26.0), "B": (30.2, 17.5)}

#: Columns of :func:`table_rows`.
TABLE_HEADER = [
    "case",
    "motion law",
    "initial",
    "after",
    "reduction",
    "paper (rad/s³)",
    "wall s",
    "evals",
    "feasible",
    "T_min s",
    "margin",
]


def case_scenario(case, motion_law_iterations=None):
    """The scenario of case "A" or "B"; optionally fewer motion-law sweeps (case B)."""
    scenario = load_scenario(bundled_scenario(f"carm_case_{case.lower()}"))
    search = scenario.optimizer.motion_law
    if search is not None and motion_law_iterations is not None:
        scenario.optimizer = dataclasses.replace(
            scenario.optimizer,
            motion_law=dataclasses.replace(search, iterations=motion_law_iterations),
        )
    return scenario


def run_case(case, iterations=None, motion_law_iterations=None, progress=None):
    """Optimise case "A" or "B"; returns ``(scenario, result)``."""
    scenario = case_scenario(case, motion_law_iterations)
    return scenario, optimize(scenario, iterations=iterations, progress=progress)


def table_row(case, result):
    """One row of the paper-style table, as strings (columns: :data:`TABLE_HEADER`)."""
    law = result.initial_motion_law.describe()
    if result.motion_law_history:
        law += " → optimised nodes"
    paper = PAPER_FIGURES.get(case.upper())
    paper_text = f"{paper[0]:g} → {paper[1]:g} ({paper[0] / paper[1]:.2f}×)" if paper else ""
    return [
        case.upper(),
        law,
        f"{result.initial_cost:.2f}",
        f"{result.cost:.2f}",
        f"{result.reduction:.2f}×",
        paper_text,
        f"{result.wall_time_s:.1f}",
        str(result.evaluations),
        "yes" if result.feasible else "NO",
        *envelope_cells(result.envelope),
    ]


def envelope_cells(envelope):
    """The table's speed-envelope cells: shortest traversal (s), margin @ time."""
    if envelope is None:
        return ["-", "-"]
    return [
        f"{envelope.min_duration_s:.2f}",
        f"{envelope.margin:.3f} @ {envelope.law.time_s:.2f} s",
    ]


def format_table(rows, iterations):
    """The rows as an aligned text table."""
    header = list(TABLE_HEADER)
    header[3] = f"after {iterations} it."
    widths = [max(len(str(r[k])) for r in rows + [header]) for k in range(len(header))]
    line = "  ".join(h.ljust(w) for h, w in zip(header, widths))
    body = ["  ".join(str(c).ljust(w) for c, w in zip(row, widths)).rstrip() for row in rows]
    return "\n".join([line, "-" * len(line)] + body)


def law_search_note(case, result):
    """For case B, what the motion-law search did before the path was relaxed."""
    if not result.motion_law_history:
        return ""
    return (
        f"case {case.upper()}: the {result.initial_motion_law.describe()} law costs "
        f"{result.motion_law_history[0]:.2f} {result.units} on the initial path; "
        f"optimising its nodes brings it to {result.initial_cost:.2f} "
        f"(paper: 123 → 30.2)"
    )
