"""``drakerelax batch``: many scenarios (or one file's ``sweep:``) as Dask tasks; resumable."""

import sys
from pathlib import Path

from drakerelax.cli.common import SCENARIO_HELP, check_out_folder
from drakerelax.errors import DrakeRelaxError


def add_parser(sub):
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
        "--task-time-budget",
        type=float,
        default=None,
        help="time limit per task, s: its search stops there with the best path so far, "
        "and a task still running at twice that plus a minute is cancelled (an error row)",
    )
    bat.add_argument(
        "--dashboard", action="store_true", help="serve the local cluster's dashboard on :8787"
    )
    bat.add_argument("--quiet", action="store_true", help="no progress on stderr")
    bat.set_defaults(func=run)


def run(args):
    from drakerelax.batch import batch

    if args.workers is not None and args.workers < 1:
        raise DrakeRelaxError(f"--workers: must be ≥ 1, got {args.workers}")
    check_out_folder(args.out)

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
        task_time_budget_s=args.task_time_budget,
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
