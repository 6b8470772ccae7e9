"""The ``drakerelax`` command's parser: the shared options, and one sub-parser per
subcommand module (each module's ``add_parser(sub)`` adds its options and sets its
``run(args)`` as ``func``)."""

import argparse
import sys

from drakerelax.cli import (
    batch,
    check,
    demo,
    export,
    listing,
    optimize,
    replan,
    schema,
    seed,
    show,
)
from drakerelax.limits import one_line

#: The subcommands, in the order ``--help`` lists them.
SUBCOMMANDS = (demo, optimize, replan, batch, show, check, export, seed, listing, schema)


class Parser(argparse.ArgumentParser):
    """argparse, with a bad argument reported as one line (exit 2), like bad input."""

    def error(self, message):
        print(f"drakerelax: error: {one_line(message)}", file=sys.stderr)
        sys.exit(2)


def build_parser():
    from drakerelax import __version__

    parser = Parser(
        prog="drakerelax",
        description="Trajectory optimisation for the relaxed end-effector path "
        "(Alatartsev et al., ICINCO 2014) on Drake.",
    )
    parser.add_argument("--version", action="version", version=f"drakerelax {__version__}")
    parser.add_argument(
        "--debug", action="store_true", help="show the traceback of an error, not only its line"
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for command in SUBCOMMANDS:
        command.add_parser(sub)
    return parser
