"""``drakerelax replan``: continue a saved result after a change of its scenario, under a
time budget (:func:`drakerelax.search.replan.replan`)."""

import sys
from pathlib import Path

from drakerelax.cli.common import SCENARIO_HELP, check_out_folder, print_violations


def add_parser(sub):
    cmd = sub.add_parser(
        "replan", help="continue a saved result under a changed scenario, within a time budget"
    )
    cmd.add_argument("scenario", help="the changed " + SCENARIO_HELP)
    cmd.add_argument(
        "--from",
        dest="previous",
        required=True,
        help="folder of the result to continue (written by optimize, with parameters.json)",
    )
    cmd.add_argument(
        "--time-budget", type=float, default=None, help="wall-time budget, s (default: 2)"
    )
    cmd.add_argument("--method", default="minimax", help="search method (default: minimax)")
    cmd.add_argument("--out", default="out", help="output folder (default: ./out)")
    cmd.set_defaults(func=run)


def run(args):
    from drakerelax.scenario import load_scenario
    from drakerelax.search.replan import REPLAN_BUDGET_S, replan

    check_out_folder(args.out)
    scenario = load_scenario(args.scenario)
    budget = REPLAN_BUDGET_S if args.time_budget is None else args.time_budget
    result = replan(scenario, args.previous, time_budget_s=budget, method=args.method)
    out = Path(args.out)
    result.save(out)
    print(
        f"{scenario.name}: replanned from {args.previous}: {result.cost_name} "
        f"{result.initial_cost:.4g} → {result.cost:.4g} {result.units} in "
        f"{result.iterations} iterations, {result.evaluations} evaluations, "
        f"{result.wall_time_s:.2f} s of {budget:g} s (stopped: {result.stopped_by})"
    )
    print(f"files written to {out.resolve()}")
    if not result.feasible:
        print("no feasible trajectory:", file=sys.stderr)
        print_violations(result, sys.stderr)
        return 1
    return 0
