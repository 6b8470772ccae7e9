"""``drakerelax seed``: the IK branches at via-point 0 and the nominal cost of each."""

import sys

from drakerelax.cli.common import SCENARIO_HELP


def add_parser(sub):
    seed = sub.add_parser(
        "seed", help="list the IK branches at via-point 0 and the nominal cost of each"
    )
    seed.add_argument("scenario", help=SCENARIO_HELP)
    seed.set_defaults(func=run)


def run(args):
    from drakerelax.scenario import load_scenario
    from drakerelax.scenario.seed import choose_branch, seed_branches

    scenario = load_scenario(args.scenario)
    robot = scenario.robot
    branches = seed_branches(
        robot,
        scenario.volumes,
        scenario.motion_law,
        scenario.cost,
        scenario.sample_rate_hz,
        scenario.clearance,  # each branch's nominal path checked for collisions too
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
