"""``drakerelax show``: a scenario with every shorthand expanded."""

from drakerelax.cli.common import SCENARIO_HELP


def add_parser(sub):
    show = sub.add_parser("show", help="print a scenario with every shorthand expanded")
    show.add_argument("scenario", help=SCENARIO_HELP)
    show.set_defaults(func=run)


def run(args):
    from drakerelax.scenario import dump_spec, expand, load_spec, scenario_path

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
