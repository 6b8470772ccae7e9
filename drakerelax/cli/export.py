"""``drakerelax export``: a saved result as a robot program."""

from pathlib import Path

from drakerelax.errors import DrakeRelaxError


def add_parser(sub):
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
    export.set_defaults(func=run)


def run(args):
    from drakerelax.io.program import export

    if args.rate is not None and not args.rate > 0:
        raise DrakeRelaxError(f"--rate: must be > 0 Hz, got {args.rate:g}")
    path = export(args.out_dir, args.format, args.rate, args.out_file)
    print(f"{args.format} program written to {Path(path).resolve()}")
    return 0
