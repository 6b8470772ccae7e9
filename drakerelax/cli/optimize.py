"""``drakerelax optimize``: optimise a scenario file and write its results (and, for a
scenario with ``placement``, the base placement search)."""

import sys
from pathlib import Path

from drakerelax.cli.common import (
    SCENARIO_HELP,
    STRICT_HELP,
    check_out_folder,
    envelope_line,
    print_unchecked,
    print_violations,
    run_search,
)
from drakerelax.errors import DrakeRelaxError, ScenarioError


def add_parser(sub):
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
        help="rubber_band: sweeps over all via-volumes (default: the file's "
        "optimizer.iterations, 10); minimax: SLP steps at most (default: "
        "optimizer.minimax.iterations, 500; it stops sooner when its trust region or its gain "
        "falls below its floor, or at optimizer.minimax.max_evaluations); global: not taken "
        "(its budget is optimizer.global_search.restarts and max_evaluations)",
    )
    opt.add_argument("--time-budget", type=float, default=None, help="wall-time budget, s")
    opt.add_argument(
        "--start",
        default=None,
        metavar="RESULT_DIR",
        help="continue from a saved result (its parameters.json), also under a changed "
        "scenario of the same shape",
    )
    opt.add_argument(
        "--strategy",
        default=None,
        choices=["basin_hopping", "branches", "restarts", "cma"],
        help="global method: its strategy (default: the file's optimizer.global_search.strategy)",
    )
    opt.add_argument(
        "--max-evaluations",
        type=int,
        default=None,
        help="evaluation budget of the method (global: over all its local runs)",
    )
    opt.add_argument("--seed", type=int, default=None, help="global method: its random seed")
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
    opt.add_argument("--strict", action="store_true", help=STRICT_HELP)
    opt.set_defaults(func=run)


#: A nominal path whose law needs more than this many times its duration T (on the
#: speed envelope) is refused up front: relaxing the path cannot make up for it.
FAR_TOO_SHORT = 1.5


def _check_duration(scenario):
    """One-line error, before the search, when the motion law's duration is far too
    short for the nominal path (on the grid and by the toppra speed envelope)."""
    from drakerelax.check.envelope import trajectory_envelope
    from drakerelax.evaluation.evaluator import Evaluator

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


def run(args):
    from drakerelax.scenario import load_scenario
    from drakerelax.trajectory import robot_program

    check_out_folder(args.out)
    scenario = load_scenario(args.scenario)
    if args.strict:
        scenario.require_every_bound()
    if scenario.seed_note:
        print(scenario.seed_note, file=sys.stderr)
    print_unchecked(scenario, sys.stderr)
    if scenario.placement is not None:
        return _optimize_placement(scenario, args)
    home = scenario.home
    if args.with_approach and home is None:
        raise ScenarioError(
            "robot.home: needed for --with-approach (the rest configuration "
            "the approach starts from and the retract returns to)"
        )
    if args.start is None:
        _check_duration(scenario)
    options = {"start": args.start, "max_evaluations": args.max_evaluations}
    if args.strategy is not None or args.seed is not None:
        method = args.method or scenario.optimizer.method
        if method != "global":
            raise DrakeRelaxError(
                "--strategy, --seed: options of the global method (--method global)"
            )
        options.update(strategy=args.strategy, seed=args.seed)
    result = run_search(
        scenario,
        args.iterations,
        scenario.name,
        args.time_budget,
        args.method,
        args.quiet,
        **options,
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
    print(envelope_line(result))
    if result.program is not None:
        print(
            "program: "
            + ", ".join(f"{s.name} {s.duration_s:.3f} s" for s in result.program.segments)
            + " (trajectory.csv: column 'segment')"
        )
    print(f"files written to {out.resolve()}")
    for note in result.notes:  # the start's collision was said before the search
        if not note.startswith("the start collides"):
            print(f"note: {note}", file=sys.stderr)
    if not result.feasible:
        print("no feasible trajectory:", file=sys.stderr)
        print_violations(result, sys.stderr)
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
        print_violations(found.result, sys.stderr)
        return 1
    return 0
