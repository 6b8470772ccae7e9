"""A KR 210-class sweep from a vendor-style package (issue 21): minimax's cost,
evaluations, wall time and the IK path taken.

The package is written into a temporary folder by tests/vendor_package.py: a
ROS-Industrial-style ``kuka_kr210_support`` (xacro with $(find) and a prefix argument,
package.xml, STL/DAE meshes, ``base`` -> ``base_link`` weld, ``tool0``, no acceleration
limits) with the bundled carm_robot's kinematics, and case A's sweep (21 cones, ±100°)
with ``base_frame: base`` and the X-ray source as ``robot.tool`` on ``tool0``. The
bundled case A scenario (same kinematics, the source in the URDF) runs beside it: the
two must give the same figures.

Run from the checkout: ``.venv/bin/python benchmarks/bench_vendor_model.py``
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from vendor_package import sweep_scenario, write_package  # noqa: E402

import drakerelax as dr  # noqa: E402


def run(label, scenario, method="minimax"):
    started = time.perf_counter()
    result = dr.optimize(scenario, method)
    wall = time.perf_counter() - started
    notes = [n for n in result.notes if n.startswith(("ik:", "the nominal"))]
    print(
        f"{label:<44} ik {scenario.robot.ik_solver:<8} {result.initial_cost:9.4g} -> "
        f"{result.cost:8.4g} rad/s^3  {result.evaluations:5d} evaluations  {wall:6.1f} s  "
        f"feasible {result.feasible}" + "".join(f"\n    note: {n}" for n in notes),
        flush=True,
    )
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drake", action="store_true", help="also run with ik: drake")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        os.environ.setdefault("DRAKERELAX_CACHE_DIR", str(Path(folder) / "cache"))
        started = time.perf_counter()
        xacro, resources = write_package(Path(folder) / "ws")
        load = time.perf_counter()
        vendor = dr.scenario_from_yaml(sweep_scenario(xacro, resources), base_dir=folder)
        print(
            f"package written in {load - started:.2f} s; scenario loaded (xacro expanded, "
            f"meshes converted) in {time.perf_counter() - load:.2f} s"
        )
        run("vendor package, T = 10 s", vendor)
        bundled = dr.load_scenario("carm_case_a")
        run("bundled carm_case_a (same kinematics), 10 s", bundled)
        paper = dr.scenario_from_yaml(sweep_scenario(xacro, resources, 6.0), base_dir=folder)
        run("vendor package, T = 6 s (the paper's)", paper)
        if args.drake:
            text = sweep_scenario(xacro, resources, extra="  ik: drake")
            run("vendor package, T = 10 s, ik: drake", dr.scenario_from_yaml(text, folder))


if __name__ == "__main__":
    main()
