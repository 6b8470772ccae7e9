"""The ``drakerelax`` command: demo, optimize, batch, show, check, export, seed, list,
schema (one module per subcommand; :mod:`~drakerelax.cli.parser` puts them together).

``optimize --method NAME`` picks a search method of :data:`drakerelax.search.METHODS`.

Exit codes: 0 success, 1 no feasible trajectory (violations listed), 2 bad input
(one-line message on stderr), 130 interrupted before any result existed.
"""

import contextlib
import math
import signal
import sys
import traceback
from pathlib import Path

from drakerelax.cli import startup
from drakerelax.cli.parser import build_parser
from drakerelax.errors import DrakeRelaxError
from drakerelax.limits import one_line, quote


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
    # Until the try below, a Ctrl-C is still startup's (exit 130, no traceback): parsing
    # the arguments and installing the handlers must not open a window without either.
    args = build_parser().parse_args(argv)
    received, restore = _interrupt_on_signals()
    try:
        startup.imports_done()
        _check_arguments(args)
        out = getattr(args, "out", None)
        from drakerelax.io import output_lock

        with output_lock(out) if out else contextlib.nullcontext():
            code = args.func(args)
        if received and code != 130:  # 130: the command said what it kept itself (batch)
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
