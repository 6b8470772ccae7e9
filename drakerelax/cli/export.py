"""``drakerelax export``: a saved result as a robot program."""

import math
from pathlib import Path

from drakerelax.errors import DrakeRelaxError

#: The formats of drakerelax.io.program.FORMATS, listed here so that ``--help`` imports
#: nothing heavy (tests/test_cli_items.py checks the two agree).
FORMATS = ("ros2", "rosbag2", "urscript")
DEFAULT_TOPIC = "/joint_trajectory_controller/joint_trajectory"


def add_parser(sub):
    export = sub.add_parser("export", help="write a saved result as a robot program")
    export.add_argument("out_dir", help="folder of a saved result (optimize --out)")
    export.add_argument(
        "--format",
        required=True,
        type=str.lower,
        choices=FORMATS,
        help="ros2: a trajectory_msgs/msg/JointTrajectory as YAML; rosbag2: a ROS 2 bag "
        "folder (MCAP) with that message on --topic, for `ros2 bag play`; urscript: movej "
        "to the start, then one servoj per controller period (any case)",
    )
    export.add_argument(
        "--rate",
        type=float,
        default=None,
        help="points per second (default: the saved rate for ros2 and rosbag2, 500 Hz for "
        "urscript)",
    )
    export.add_argument(
        "--topic",
        default=None,
        help=f"rosbag2 only: the topic the message is recorded on (default: {DEFAULT_TOPIC})",
    )
    export.add_argument(
        "--out",
        dest="out_file",  # a file, not an output folder (main() locks args.out folders)
        default=None,
        help="file (rosbag2: bag folder) to write (default: OUT_DIR/trajectory.ros2.yaml, "
        "OUT_DIR/trajectory.rosbag2 or OUT_DIR/program.script)",
    )
    export.add_argument(
        "--force", action="store_true", help="replace the output file when it exists"
    )
    export.set_defaults(func=run)


def run(args):
    from drakerelax.evaluation.costs import COSTS
    from drakerelax.io.program import export

    if args.rate is not None and not (args.rate > 0 and math.isfinite(args.rate)):
        raise DrakeRelaxError(f"--rate: must be a positive number of Hz, got {args.rate:g}")
    if args.out_file is not None and args.format != "rosbag2":
        from drakerelax.io.targets import check_output_file

        check_output_file(args.out_file, force=args.force)  # a folder is refused too
    path = export(
        args.out_dir,
        args.format,
        args.rate,
        args.out_file,
        topic=args.topic,
        force=args.force,
        costs=COSTS,
        argument="--format",
    )
    print(f"{args.format} program written to {Path(path).resolve()}")
    return 0
