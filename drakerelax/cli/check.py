"""``drakerelax check``: re-derive a saved result from its files and the robot model."""

from drakerelax.cli.common import SCENARIO_HELP, STRICT_HELP
from drakerelax.errors import DrakeRelaxError


def add_parser(sub):
    check = sub.add_parser(
        "check",
        help="re-derive a saved result from its files and the robot model "
        "(via-points by FK, joint limits and cost by finite differences, clearance); "
        "exit 1 on any problem",
    )
    check.add_argument("scenario", help=SCENARIO_HELP)
    check.add_argument("out_dir", help="folder with summary.json, trajectory.csv, via_points.json")
    check.add_argument("--strict", action="store_true", help=STRICT_HELP)
    check.set_defaults(func=run)


def run(args):
    from drakerelax.check.limits import BOUND_KINDS
    from drakerelax.scenario import load_scenario
    from drakerelax.testing import check_result

    scenario = load_scenario(args.scenario)
    try:
        report = check_result(scenario, args.out_dir, BOUND_KINDS if args.strict else None)
    except AssertionError as error:
        raise DrakeRelaxError(str(error).splitlines()[0]) from None
    print(report)
    return 0 if report.ok else 1
