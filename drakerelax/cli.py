"""The ``drakerelax`` command: demo, optimize, show.

``optimize --method NAME`` picks a search method of :data:`drakerelax.search.METHODS`.

Exit codes: 0 success, 1 no feasible trajectory (violations listed), 2 bad input
(one-line message on stderr), 130 interrupted before any result existed.
"""

import argparse
import sys
from pathlib import Path

from drakerelax.case_study import (
    DEMO_METHODS,
    TABLE_KEY,
    format_table,
    law_search_note,
    paper_row,
    run_case,
    table_row,
)
from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.scenario import dump_spec, expand, load_scenario, load_spec
from drakerelax.search import optimize
from drakerelax.trajectory import robot_program


def _progress_bar(total, label):
    """A tqdm bar on a terminal; nothing when stderr is not one."""
    if not sys.stderr.isatty():
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, desc=label, unit="it", leave=False)

    def update(done, cost):
        bar.n = done
        bar.set_postfix(cost=f"{cost:.4g}")
        bar.refresh()

    return update, bar.close


def _run(scenario, iterations, label, time_budget_s=None, method=None):
    total = iterations if iterations is not None else None
    update, close = _progress_bar(total, label)
    try:
        return optimize(
            scenario, method, iterations=iterations, time_budget_s=time_budget_s, progress=update
        )
    finally:
        close()


def _print_violations(result, stream):
    for violation in result.feasibility.violations[:20]:
        print(f"  violation: {violation}", file=stream)
    if len(result.feasibility.violations) > 20:
        print(f"  ... {len(result.feasibility.violations) - 20} more", file=stream)


def _envelope_line(result):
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


def cmd_demo(args):
    cases = ["A", "B", "C"] if args.case is None else [args.case.upper()]
    methods = args.methods.split(",") if args.methods else None
    if args.report and not args.out:
        args.out = "out"  # each report goes next to its case's files: out/case_x/
    rows, results, notes = [], [], []
    for case in cases:
        if paper_row(case):
            rows.append(paper_row(case))
        for method in methods or DEMO_METHODS[case]:
            update, close = _progress_bar(None, f"case {case}, {method}")
            try:
                scenario, result = run_case(case, method, args.iterations, progress=update)
            finally:
                close()
            results.append(result)
            rows.append(table_row(case, result))
            if args.out:
                # The case's own method (the scenario's) in DIR/case_x, others below it.
                out = Path(args.out) / f"case_{case.lower()}"
                if method != scenario.optimizer.method:
                    out = out / method
                result.save(out)
                if args.report:
                    from drakerelax.report import write_report

                    report = write_report(result, out / "report.html", scenario)
                    print(f"case {case}: report written to {report.resolve()}")
            if result.motion_law_history and method == "rubber_band":
                notes.append(law_search_note(case, result))
    print(
        f"C-arm case study: T = {results[0].duration_s:g} s, "
        f"{results[0].sample_rate_hz:g} Hz, cost max joint jerk (paper eq. 1)"
    )
    print(format_table(rows))
    print(TABLE_KEY)
    for note in notes:
        print(note)
    if args.out:
        print(f"files written to {Path(args.out).resolve()}")
    if not all(r.feasible for r in results):
        for r in results:
            _print_violations(r, sys.stderr)
        return 1
    return 0


def cmd_optimize(args):
    scenario = load_scenario(args.scenario)
    home = scenario.home
    if args.with_approach and home is None:
        raise ScenarioError(
            "robot.home: needed for --with-approach (the rest configuration "
            "the approach starts from and the retract returns to)"
        )
    result = _run(scenario, args.iterations, scenario.name, args.time_budget, args.method)
    if args.with_approach:
        robot = scenario.robot
        result = result.with_program(
            robot_program(
                result.trajectory,
                home,
                robot.velocity_limits,
                robot.acceleration_limits,
                robot.jerk_limits,
                scenario.sample_rate_hz,
            )
        )
    out = Path(args.out)
    result.save(out)
    if args.report:
        from drakerelax.report import write_report

        print(f"report written to {write_report(result, out / 'report.html', scenario).resolve()}")
    print(
        f"{scenario.name}: {result.cost_name} {result.initial_cost:.4g} → {result.cost:.4g} "
        f"{result.units} ({result.reduction:.2f}×) in {result.iterations} iterations, "
        f"{result.evaluations} evaluations, {result.wall_time_s:.1f} s "
        f"({result.method}; stopped: {result.stopped_by})"
    )
    print(_envelope_line(result))
    if result.program is not None:
        print(
            "program: "
            + ", ".join(f"{s.name} {s.duration_s:.3f} s" for s in result.program.segments)
            + " (trajectory.csv: column 'segment')"
        )
    print(f"files written to {out.resolve()}")
    if not result.feasible:
        print("no feasible trajectory:", file=sys.stderr)
        _print_violations(result, sys.stderr)
        return 1
    return 0


def cmd_show(args):
    print(dump_spec(expand(load_spec(args.scenario))), end="")
    return 0


def build_parser():
    parser = argparse.ArgumentParser(
        prog="drakerelax",
        description="Trajectory optimisation for the relaxed end-effector path "
        "(Alatartsev et al., ICINCO 2014) on Drake.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run the paper's C-arm case study and print the table")
    demo.add_argument(
        "--case", choices=["A", "B", "C", "a", "b", "c"], help="one case (default: all three)"
    )
    demo.add_argument(
        "--methods",
        default=None,
        help="comma-separated methods to run on each case (default: rubber_band "
        "and minimax for A and B, minimax for C; global is slower)",
    )
    demo.add_argument(
        "--iterations",
        type=int,
        default=None,
        help="rubber-band sweeps (default: the scenario's, 10)",
    )
    demo.add_argument("--out", default=None, help="write each case's files into DIR/case_x")
    demo.add_argument(
        "--report",
        action="store_true",
        help="also write report.html into each case's folder (default DIR: ./out)",
    )
    demo.set_defaults(func=cmd_demo)
    opt = sub.add_parser("optimize", help="optimise a scenario file and write its results")
    opt.add_argument("scenario", help="scenario YAML file")
    opt.add_argument(
        "--method",
        default=None,
        help="search method: minimax (default), rubber_band or global "
        "(default: the file's optimizer.method)",
    )
    opt.add_argument(
        "--iterations",
        type=int,
        default=None,
        help="iterations of the method: sweeps of rubber_band, SLP steps of "
        "minimax (default: the file's)",
    )
    opt.add_argument("--time-budget", type=float, default=None, help="wall-time budget, s")
    opt.add_argument("--out", default="out", help="output folder (default: ./out)")
    opt.add_argument(
        "--report",
        action="store_true",
        help="also write report.html (3D scene, plots, summary) into the folder",
    )
    opt.add_argument(
        "--with-approach",
        action="store_true",
        help="export approach from robot.home + motion + retract to home "
        "(jerk-limited joint moves) in trajectory.csv, with a 'segment' column",
    )
    opt.set_defaults(func=cmd_optimize)
    show = sub.add_parser("show", help="print a scenario with every shorthand expanded")
    show.add_argument("scenario", help="scenario YAML file")
    show.set_defaults(func=cmd_show)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    if getattr(args, "iterations", None) is not None and args.iterations < 0:
        print("drakerelax: error: --iterations: must be ≥ 0", file=sys.stderr)
        return 2
    try:
        return args.func(args)
    except DrakeRelaxError as error:
        print(f"drakerelax: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("drakerelax: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
