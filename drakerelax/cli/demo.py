"""``drakerelax demo``: the paper's C-arm case study, printed as a table."""

import sys
from pathlib import Path

from drakerelax.cli.common import check_out_folder, print_violations, progress_bar


def add_parser(sub):
    demo = sub.add_parser("demo", help="run the paper's C-arm case study and print the table")
    demo.add_argument(
        "--case",
        choices=["A", "B", "C", "P", "a", "b", "c", "p"],
        help="one case (default: all; P is case A around a patient, with clearance)",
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
        help="rubber-band sweeps (default: the scenario's, 10); the other methods keep "
        "their own stops",
    )
    demo.add_argument("--out", default=None, help="write each case's files into DIR/case_x")
    demo.add_argument(
        "--report",
        action="store_true",
        help="also write report.html into each case's folder (default DIR: ./out)",
    )
    demo.add_argument("--quiet", action="store_true", help="no progress on stderr")
    demo.set_defaults(func=run)


def run(args):
    from drakerelax.batch.case_study import (
        DEMO_METHODS,
        TABLE_KEY,
        clearance_note,
        format_table,
        law_search_note,
        paper_row,
        run_case,
        table_row,
    )

    cases = ["A", "B", "C", "P"] if args.case is None else [args.case.upper()]
    methods = args.methods.split(",") if args.methods else None
    if args.report and not args.out:
        args.out = "out"  # each report goes next to its case's files: out/case_x/
    if args.out:
        check_out_folder(args.out)
    rows, results, notes = [], [], []
    for case in cases:
        if paper_row(case):
            rows.append(paper_row(case))
        for method in methods or DEMO_METHODS[case]:
            update, close = progress_bar(None, f"case {case}, {method}", args.quiet)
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
            if result.clearance is not None:
                notes.append(clearance_note(case, result))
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
            print_violations(r, sys.stderr)
        return 1
    return 0
