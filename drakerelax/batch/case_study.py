"""The paper's C-arm case study (§4.2) on the bundled robot: run it, tabulate it.

Cases A (trapezoidal law fixed) and B (the law's nodes first, then the path) are the
paper's, run with its rubber band and with ``minimax``; case C (law and path jointly)
goes beyond it. Used by ``drakerelax demo`` and by the notebooks, so that both show
the same figures.
"""

import dataclasses

from drakerelax.scenario import bundled_scenario, load_scenario
from drakerelax.search import optimize

#: The paper's figures (§4.2), rad/s³, on its own (unpublished) geometry:
#: initial cost and cost after 10 iterations.
PAPER_FIGURES = {"A": (123.0, 26.0), "B": (30.2, 17.5)}

#: What each case optimises (the table's "law" column).
CASE_LAWS = {"A": "fixed", "B": "law first", "C": "law jointly", "P": "fixed, patient"}

#: The bundled scenario of each case; P is case A around a patient on a table, with a
#: 5 cm clearance kept (``carm_patient.yaml``).
CASE_SCENARIOS = {"A": "carm_case_a", "B": "carm_case_b", "C": "carm_case_c", "P": "carm_patient"}

#: The methods the demo runs on each case by default, in table order.
DEMO_METHODS = {
    "A": ("rubber_band", "minimax"),
    "B": ("rubber_band", "minimax"),
    "C": ("minimax",),
    "P": ("minimax",),
}

#: Columns of :func:`table_row`; :data:`TABLE_KEY` says what they mean.
TABLE_HEADER = [
    "case",
    "method",
    "law",
    "initial",
    "final",
    "reduction",
    "evals",
    "wall s",
    "feasible",
    "T_min s",
]
TABLE_KEY = (
    "law: trapezoidal kept (A), its 11 nodes optimised before the path (B, the paper's) or\n"
    "with it (C); P is case A around a patient on a table, a 5 cm clearance kept.\n"
    "initial, final: max joint jerk, rad/s³ (B: after its law search).\n"
    "T_min s: the shortest traversal of the final path within the joint limits (toppra).\n"
    "paper: the paper's figures, on its own geometry."
)


def case_scenario(case, motion_law_iterations=None):
    """The scenario of case "A", "B", "C" or "P"; optionally fewer law sweeps (case B)."""
    scenario = load_scenario(bundled_scenario(CASE_SCENARIOS[case.upper()]))
    search = scenario.optimizer.motion_law
    if search is not None and motion_law_iterations is not None:
        scenario.optimizer = dataclasses.replace(
            scenario.optimizer,
            motion_law=dataclasses.replace(search, iterations=motion_law_iterations),
        )
    return scenario


def run_case(
    case, method=None, iterations=None, motion_law_iterations=None, progress=None, **settings
):
    """Optimise case "A", "B" or "C" (with its scenario's method unless ``method``);
    ``iterations`` applies to the rubber band. Returns ``(scenario, result)``."""
    scenario = case_scenario(case, motion_law_iterations)
    method = method or scenario.optimizer.method
    if method != "rubber_band":
        iterations = None
    result = optimize(scenario, method, iterations=iterations, progress=progress, **settings)
    return scenario, result


def paper_row(case):
    """The paper's own figures as a table row, or None (case C is not in the paper)."""
    if case.upper() not in PAPER_FIGURES:
        return None
    initial, final = PAPER_FIGURES[case.upper()]
    return [
        case.upper(),
        "paper",
        CASE_LAWS[case.upper()],
        f"{initial:g}",
        f"{final:g}",
        f"{initial / final:.2f}×",
        "",
        "",
        "",
        "",
    ]


def table_row(case, result):
    """One row of the table, as strings (columns: :data:`TABLE_HEADER`)."""
    envelope = result.envelope
    return [
        case.upper(),
        result.method,
        CASE_LAWS.get(case.upper(), ""),
        f"{result.initial_cost:.4g}",
        f"{result.cost:.4g}",
        f"{result.reduction:.3g}×",
        str(result.evaluations),
        f"{result.wall_time_s:.1f}",
        "yes" if result.feasible else "NO",
        f"{envelope.min_duration_s:.2f}" if envelope is not None else "-",
    ]


def format_table(rows):
    """The rows as an aligned text table (numbers right-aligned)."""
    header = list(TABLE_HEADER)
    widths = [max(len(str(r[k])) for r in rows + [header]) for k in range(len(header))]
    left = {0, 1, 2, 8}

    def line(cells):
        return "  ".join(
            str(c).ljust(w) if k in left else str(c).rjust(w)
            for k, (c, w) in enumerate(zip(cells, widths))
        ).rstrip()

    top = line(header)
    return "\n".join([top, "-" * len(top)] + [line(row) for row in rows])


def clearance_note(case, result):
    """For a case with obstacles, the clearance of the initial and the final path."""
    c, c0 = result.clearance, result.initial_clearance
    if c is None:
        return ""
    return (
        f"case {case.upper()}: clearance to the obstacles {1e3 * c0.min_clearance_m:.1f} mm "
        f"(initial, {c0.pair[1]}) → {1e3 * c.min_clearance_m:.1f} mm ({c.pair[1]}), "
        f"margin {1e3 * c.margin:.0f} mm"
    )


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
