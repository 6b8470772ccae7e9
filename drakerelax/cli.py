"""The ``drakerelax`` command: demo, optimize, batch, show, check, export, seed, list.

``optimize --method NAME`` picks a search method of :data:`drakerelax.search.METHODS`.

Exit codes: 0 success, 1 no feasible trajectory (violations listed), 2 bad input
(one-line message on stderr), 130 interrupted before any result existed.
"""

import argparse
import contextlib
import math
import re
import signal
import sys
import traceback
from pathlib import Path

from drakerelax.case_study import (
    DEMO_METHODS,
    TABLE_KEY,
    clearance_note,
    format_table,
    law_search_note,
    paper_row,
    run_case,
    table_row,
)
from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.io import output_lock
from drakerelax.limits import one_line, quote
from drakerelax.scenario import dump_spec, expand, load_scenario, load_spec, scenario_path
from drakerelax.search import optimize
from drakerelax.trajectory import robot_program


def _progress_bar(total, label, quiet=False):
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


def _run(scenario, iterations, label, time_budget_s=None, method=None, quiet=False):
    total = iterations if iterations is not None else None
    update, close = _progress_bar(total, label, quiet)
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
    cases = ["A", "B", "C", "P"] if args.case is None else [args.case.upper()]
    methods = args.methods.split(",") if args.methods else None
    if args.report and not args.out:
        args.out = "out"  # each report goes next to its case's files: out/case_x/
    if args.out:
        _check_out_folder(args.out)
    rows, results, notes = [], [], []
    for case in cases:
        if paper_row(case):
            rows.append(paper_row(case))
        for method in methods or DEMO_METHODS[case]:
            update, close = _progress_bar(None, f"case {case}, {method}", args.quiet)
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
            _print_violations(r, sys.stderr)
        return 1
    return 0


def _check_out_folder(out):
    """``--out`` must be a folder (or not exist yet): checked before anything runs."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise DrakeRelaxError(f"--out: {out} is a file, not a folder")
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise DrakeRelaxError(f"--out: {parent} is a file, not a folder")
            break


#: A nominal path whose law needs more than this many times its duration T (on the
#: speed envelope) is refused up front: relaxing the path cannot make up for it.
FAR_TOO_SHORT = 1.5


def _check_duration(scenario):
    """One-line error, before the search, when the motion law's duration is far too
    short for the nominal path (on the grid and by the toppra speed envelope)."""
    from drakerelax.check.envelope import trajectory_envelope
    from drakerelax.evaluator import Evaluator

    nominal = Evaluator.of(scenario).initial()
    if nominal.feasibility.ok:
        return
    robot, law = scenario.robot, nominal.trajectory.motion_law
    try:
        envelope = trajectory_envelope(
            nominal.trajectory, robot.velocity_limits, robot.acceleration_limits
        )
    except DrakeRelaxError:
        return
    if envelope is None or not envelope.margin > FAR_TOO_SHORT:
        return
    T = law.duration
    raise ScenarioError(
        f"motion_law.{law.kind}.duration: {T:g} s is far too short for the nominal path: "
        f"this law's shape needs at least {T * envelope.margin:.4g} s within the joint "
        f"limits ({envelope.law.limit} at t = {envelope.law.time_s:.3g} s), and the "
        f"fastest traversal of the path (toppra) takes {envelope.min_duration_s:.4g} s"
    )


def cmd_optimize(args):
    _check_out_folder(args.out)
    scenario = load_scenario(args.scenario)
    if scenario.seed_note:
        print(scenario.seed_note, file=sys.stderr)
    if scenario.placement is not None:
        return _optimize_placement(scenario, args)
    home = scenario.home
    if args.with_approach and home is None:
        raise ScenarioError(
            "robot.home: needed for --with-approach (the rest configuration "
            "the approach starts from and the retract returns to)"
        )
    _check_duration(scenario)
    result = _run(
        scenario, args.iterations, scenario.name, args.time_budget, args.method, args.quiet
    )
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


def _optimize_placement(scenario, args):
    """``optimize`` on a scenario with ``placement``: the base placement search; writes
    placement.csv and DIR/best/{scenario.yaml, summary.json, trajectory.csv, via_points.json}."""
    from drakerelax.search.placement import place

    def line(p):
        if args.quiet:
            return
        figures = (
            f"{p.cost:.4g} {scenario.units}, shortest T {p.shortest_duration_s:.3f} s"
            if p.optimised
            else p.screen
        )
        print(
            f"placement {p.index} ({p.stage}): ({p.position[0]:.3f}, {p.position[1]:.3f}, "
            f"{p.position[2]:.3f}) m, yaw {p.yaw_deg:.1f}°: {figures}",
            file=sys.stderr,
            flush=True,
        )

    found = place(scenario, progress=line)
    out = Path(args.out)
    found.save(out)
    if args.report:
        from drakerelax.report import write_report

        report = write_report(found.result, out / "best" / "report.html")
        print(f"report written to {report.resolve()}")
    reference = found.reference
    print(
        f"{scenario.name}: {len(found.placements)} placements tried "
        f"({sum(p.optimised for p in found.placements)} optimised), "
        f"{found.wall_time_s:.1f} s, objective {found.objective}"
    )
    if reference is not None and reference.optimised:
        print(
            f"the file's own base pose: {reference.cost:.4g} {scenario.units}, shortest "
            f"feasible duration {reference.shortest_duration_s:.3f} s (T × margin "
            f"{reference.margin:.3f})"
        )
    print(found.line())
    for note in found.notes:
        print(note, file=sys.stderr)
    print(f"files written to {out.resolve()} (placement.csv, best/)")
    if not found.result.feasible:
        print("no feasible trajectory at the chosen placement:", file=sys.stderr)
        _print_violations(found.result, sys.stderr)
        return 1
    return 0


def cmd_batch(args):
    from drakerelax.batch import batch

    if args.workers is not None and args.workers < 1:
        raise DrakeRelaxError(f"--workers: must be ≥ 1, got {args.workers}")
    _check_out_folder(args.out)

    def line(row):
        if args.quiet:
            return
        figures = f"cost {row['cost']:.4g}" if row["status"] == "done" else row["error"]
        print(f"{row['task']}: {row['status']}: {figures}", file=sys.stderr, flush=True)

    result = batch(
        args.scenarios,
        args.out,
        scheduler=args.scheduler,
        workers=args.workers,
        method=args.method,
        iterations=args.iterations,
        time_budget_s=args.time_budget,
        dashboard=args.dashboard,
        progress=line,
    )
    print(result.line())
    for row in result.rows:
        if row["status"] == "error":
            print(f"  {row['task']}: {row['error']}", file=sys.stderr)
    print(f"files written to {Path(args.out).resolve()} (batch.csv, batch.html)")
    if result.interrupted:
        print("drakerelax: interrupted: the finished tasks are kept", file=sys.stderr)
        return 130
    return 0 if result.count("error") == 0 else 1


def cmd_show(args):
    spec = load_spec(scenario_path(args.scenario))
    text = dump_spec(expand(spec))
    if not spec.robot.q_seed:  # not "q_seed: []": say what happens without one
        text = "\n".join(
            "  # q_seed: not given: the cheapest IK branch (drakerelax seed SCENARIO)"
            if line.strip() == "q_seed: []"
            else line
            for line in text.split("\n")
        )
    print(text, end="")
    return 0


def cmd_check(args):
    from drakerelax.testing import check_result

    scenario = load_scenario(args.scenario)
    try:
        report = check_result(scenario, args.out_dir)
    except AssertionError as error:
        raise DrakeRelaxError(str(error).splitlines()[0]) from None
    print(report)
    return 0 if report.ok else 1


def cmd_export(args):
    from drakerelax.io.program import export

    if args.rate is not None and not args.rate > 0:
        raise DrakeRelaxError(f"--rate: must be > 0 Hz, got {args.rate:g}")
    path = export(args.out_dir, args.format, args.rate, args.out_file)
    print(f"{args.format} program written to {Path(path).resolve()}")
    return 0


def cmd_seed(args):
    from drakerelax.scenario.seed import choose_branch, seed_branches

    scenario = load_scenario(args.scenario)
    robot = scenario.robot
    branches = seed_branches(
        robot, scenario.volumes, scenario.motion_law, scenario.cost, scenario.sample_rate_hz
    )
    how = (
        "closed-form IK"
        if robot.analytic_ik is not None and robot.ik != "drake"
        else "Drake IK, seeded multi-start"
    )
    print(f"{scenario.name}: {len(branches)} IK branches at via-point 0 ({how})")
    for branch in branches:
        print("  " + branch.line(scenario.units))
    if branches and any(b.reaches for b in branches):
        best = choose_branch(branches, robot.position_lower, robot.position_upper)
        given = " (the file gives its own q_seed)" if scenario.seed_choice is None else ""
        print(f"without q_seed the loader takes {best.index}: {best.label}{given}")
        return 0
    print("no branch reaches every via-point", file=sys.stderr)
    return 1


def cmd_list(args):
    from drakerelax.robot import models_dir

    root = models_dir()
    print("robots (robot.model):")
    for path in sorted((root / "robots").glob("*.*")):
        head = f"  package://drakerelax/robots/{path.name}  "
        print(head + _first_comment(path, 100 - len(head)))
    print("scenarios (by name, or package://drakerelax/scenarios/<name>.yaml):")
    for path in sorted((root / "scenarios").glob("*.yaml")):
        head = f"  {path.stem}  "
        print(head + _first_comment(path, 100 - len(head)))
    return 0


def _first_comment(path, width):
    """A one-line description (at most ``width`` characters) from a model's or
    scenario's leading comment."""
    text = path.read_text()
    if path.suffix == ".yaml":
        lines = [line.lstrip("# ").strip() for line in text.splitlines() if line.startswith("#")]
    else:
        start = text.find("<!--")
        body = text[start + 4 : text.find("-->", start)] if start >= 0 else ""
        lines = [line.strip() for line in body.splitlines()]
    while lines and not lines[0]:
        lines.pop(0)
    paragraph = " ".join(lines[: lines.index("")] if "" in lines else lines)
    line = re.split(r"\.\s+(?=[A-Z])", paragraph)[0].rstrip(".")
    return line if len(line) <= width else line[: width - 3] + "..."


SCENARIO_HELP = "scenario YAML file, bundled name (carm_case_a) or package:// URL"


def build_parser():
    from drakerelax import __version__

    parser = _Parser(
        prog="drakerelax",
        description="Trajectory optimisation for the relaxed end-effector path "
        "(Alatartsev et al., ICINCO 2014) on Drake.",
    )
    parser.add_argument("--version", action="version", version=f"drakerelax {__version__}")
    parser.add_argument(
        "--debug", action="store_true", help="show the traceback of an error, not only its line"
    )
    sub = parser.add_subparsers(dest="command", required=True)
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
        help="rubber-band sweeps (default: the scenario's, 10)",
    )
    demo.add_argument("--out", default=None, help="write each case's files into DIR/case_x")
    demo.add_argument(
        "--report",
        action="store_true",
        help="also write report.html into each case's folder (default DIR: ./out)",
    )
    demo.add_argument("--quiet", action="store_true", help="no progress on stderr")
    demo.set_defaults(func=cmd_demo)
    opt = sub.add_parser("optimize", help="optimise a scenario file and write its results")
    opt.add_argument("scenario", help=SCENARIO_HELP)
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
    opt.add_argument("--quiet", action="store_true", help="no progress on stderr")
    opt.set_defaults(func=cmd_optimize)
    bat = sub.add_parser(
        "batch",
        help="run many scenarios (or one file's sweep:) as Dask tasks; resumable",
    )
    bat.add_argument("scenarios", nargs="+", metavar="SCENARIO", help=SCENARIO_HELP)
    bat.add_argument("--out", required=True, help="output folder: one sub-folder per task")
    where = bat.add_mutually_exclusive_group()
    where.add_argument(
        "--scheduler", default=None, help="address of a running Dask scheduler (tcp://host:8786)"
    )
    where.add_argument(
        "--workers",
        type=int,
        default=None,
        help="worker processes of the local cluster (default: one per core)",
    )
    bat.add_argument("--method", default=None, help="search method (default: each file's)")
    bat.add_argument("--iterations", type=int, default=None, help="iterations of the method")
    bat.add_argument("--time-budget", type=float, default=None, help="wall-time budget per task, s")
    bat.add_argument(
        "--dashboard", action="store_true", help="serve the local cluster's dashboard on :8787"
    )
    bat.add_argument("--quiet", action="store_true", help="no progress on stderr")
    bat.set_defaults(func=cmd_batch)
    show = sub.add_parser("show", help="print a scenario with every shorthand expanded")
    show.add_argument("scenario", help=SCENARIO_HELP)
    show.set_defaults(func=cmd_show)
    check = sub.add_parser(
        "check",
        help="re-derive a saved result from its files and the robot model "
        "(limits, via-points, cost); exit 1 on any problem",
    )
    check.add_argument("scenario", help=SCENARIO_HELP)
    check.add_argument("out_dir", help="folder with summary.json, trajectory.csv, via_points.json")
    check.set_defaults(func=cmd_check)
    export = sub.add_parser("export", help="write a saved result as a robot program")
    export.add_argument("out_dir", help="folder of a saved result (optimize --out)")
    export.add_argument("--format", required=True, choices=["ros2", "urscript"])
    export.add_argument(
        "--rate",
        type=float,
        default=None,
        help="points per second (default: the saved rate for ros2, 500 Hz for urscript)",
    )
    export.add_argument(
        "--out",
        dest="out_file",  # a file, not an output folder (main() locks args.out folders)
        default=None,
        help="file to write (default: OUT_DIR/trajectory.ros2.yaml or OUT_DIR/program.script)",
    )
    export.set_defaults(func=cmd_export)
    seed = sub.add_parser(
        "seed", help="list the IK branches at via-point 0 and the nominal cost of each"
    )
    seed.add_argument("scenario", help=SCENARIO_HELP)
    seed.set_defaults(func=cmd_seed)
    listing = sub.add_parser("list", help="list the bundled robots and scenarios")
    listing.set_defaults(func=cmd_list)
    return parser


class _Parser(argparse.ArgumentParser):
    """argparse, with a bad argument reported as one line (exit 2), like bad input."""

    def error(self, message):
        print(f"drakerelax: error: {one_line(message)}", file=sys.stderr)
        sys.exit(2)


def _interrupt_on_signals():
    """Turn SIGTERM (and SIGINT) into KeyboardInterrupt in the main thread, so that both
    end a search with its best result saved; return the signals received and a function
    that restores the previous handlers."""
    received = []

    def handler(signum, frame):
        received.append(signal.Signals(signum).name)
        raise KeyboardInterrupt

    previous = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}

    def restore():
        for s, h in previous.items():
            signal.signal(s, h)

    return received, restore


def _check_arguments(args):
    """Raise DrakeRelaxError for a numeric option out of range."""
    if getattr(args, "iterations", None) is not None and args.iterations < 0:
        raise DrakeRelaxError("--iterations: must be ≥ 0")
    budget = getattr(args, "time_budget", None)
    if budget is not None and not (math.isfinite(budget) and budget > 0):
        raise DrakeRelaxError(f"--time-budget: must be a positive number of seconds, got {budget}")


def main(argv=None):
    args = build_parser().parse_args(argv)
    received, restore = _interrupt_on_signals()
    try:
        _check_arguments(args)
        out = getattr(args, "out", None)
        with output_lock(out) if out else contextlib.nullcontext():
            code = args.func(args)
        if received:
            print(
                f"drakerelax: interrupted ({received[0]}): the best result found so far "
                "was saved" + (f" to {Path(out).resolve()}" if out else ""),
                file=sys.stderr,
            )
        return code
    except DrakeRelaxError as error:
        if args.debug:
            traceback.print_exc()
        print(f"drakerelax: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:  # the output folder or a file the run reads or writes
        if args.debug:
            traceback.print_exc()
        where = f"{quote(error.filename)}: " if error.filename else ""
        print(f"drakerelax: error: {where}{one_line(error.strerror or error)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        if args.debug:
            traceback.print_exc()
        print("drakerelax: interrupted before any result existed", file=sys.stderr)
        return 130
    finally:
        restore()


if __name__ == "__main__":
    sys.exit(main())
