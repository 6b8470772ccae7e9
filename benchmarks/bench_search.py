"""Benchmark of the search methods on every scenario of the repository.

Cases A, B, C of the C-arm study (bundled scenarios), the notebook-02 UR5e weld seam (12
pose balls, free torch roll, 10° tilt, 2 mm) and the test suite's small C-arm arc. For
each scenario and method it prints the cost (initial → final), evaluations, wall time,
feasibility, whether every via-point is inside its volume (forward kinematics), and the
max jerk re-derived by third differences of positions sampled from the trajectory at
250 Hz (its ratio to the reported cost; away from the ends, where the one-sided
difference quotient is biased).

Targets (issue 10): case A with minimax ≤ 0.35 rad/s³ in ≤ 4,000 evaluations and ≤ 30 s;
case C ≤ 0.25; case B after the law-first step ≤ 4.5; minimax no higher than the rubber
band on every scenario.

Run from the top of the checkout::

    .venv/bin/python benchmarks/bench_search.py                  # everything, ~4 min
    .venv/bin/python benchmarks/bench_search.py --only A seam    # some scenarios
    .venv/bin/python benchmarks/bench_search.py --global         # also the global method
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import drakerelax as dr

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from small_case import small_carm_yaml, third_difference_jerk  # noqa: E402


def weld_seam(points=12):
    """The weld seam of notebooks/02_custom_robot.ipynb."""
    from pydrake.math import RollPitchYaw

    robot = dr.Robot(
        dr.robot.models_dir() / "robots" / "ur5e.urdf",
        "tool0",
        acceleration_limits=[8.0, 8.0, 8.0, 12.0, 12.0, 12.0],
    )
    q_seed = np.array([0.0, -1.7, 1.9, -1.8, -1.57, 0.0])
    X_start = robot.tool_pose(q_seed)
    rpy_deg = np.degrees(RollPitchYaw(X_start.rotation()).vector())
    volumes = [
        dr.PoseBall(
            X_start.translation() + [0.0, s, 0.0],
            rpy_deg,
            radius=0.002,
            axis_tolerance_deg=10,
            roll_tolerance_deg=180,
        )
        for s in np.linspace(0.0, 0.4, points)
    ]
    law = dr.Trapezoidal(duration=4.0, accel_fraction=0.2, nodes=11)
    return dr.Scenario.from_parts(robot, q_seed, volumes, law, name="weld_seam")


SCENARIOS = {
    "A": lambda: dr.load_scenario(dr.bundled_scenario("carm_case_a")),
    "B": lambda: dr.load_scenario(dr.bundled_scenario("carm_case_b")),
    "C": lambda: dr.load_scenario(dr.bundled_scenario("carm_case_c")),
    "seam": weld_seam,
    "small_arc": lambda: dr.scenario_from_yaml(small_carm_yaml()),
}

#: (label, method, settings) to run on each scenario; case C optimises its law jointly,
#: which the rubber band cannot.
RUNS = {
    "A": [("rubber_band", "rubber_band", {}), ("minimax", "minimax", {})],
    "B": [("rubber_band", "rubber_band", {}), ("minimax", "minimax", {})],
    "C": [("minimax", "minimax", {})],
    "seam": [
        ("rubber_band", "rubber_band", {"iterations": 6}),
        (
            "rubber_band per_coordinate",
            "rubber_band",
            {"iterations": 6, "step_rule": "per_coordinate"},
        ),
        ("minimax", "minimax", {}),
    ],
    "small_arc": [("rubber_band", "rubber_band", {"iterations": 10}), ("minimax", "minimax", {})],
}
GLOBAL_RUN = ("global (3 restarts)", "global", {"strategy": "restarts", "max_evaluations": 16000})


def moved(result, scenario):
    """Largest |u| of each parameter name over the via-points, in units of its bound."""
    extent = {}
    for point, volume in zip(result.via_points, scenario.volumes):
        for name, value, bound in zip(volume.parameter_names, point.u, volume.upper):
            if bound > 0:
                extent[name] = max(extent.get(name, 0.0), abs(value) / bound)
    return " ".join(f"{k} {v:.2f}" for k, v in extent.items())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=list(SCENARIOS), choices=list(SCENARIOS))
    parser.add_argument("--global", dest="with_global", action="store_true")
    args = parser.parse_args()
    print(
        f"{'scenario':10s} {'method':28s} {'initial':>8s} {'final':>8s} {'evals':>6s} "
        f"{'wall s':>7s} {'ok':>3s} {'in':>3s} {'3rd-diff/cost':>13s}  stopped / moved"
    )
    for name in args.only:
        runs = RUNS[name] + ([GLOBAL_RUN] if args.with_global and name != "C" else [])
        for label, method, settings in runs:
            scenario = SCENARIOS[name]()
            started = time.perf_counter()
            result = dr.optimize(scenario, method, **settings)
            wall = time.perf_counter() - started
            inside = all(p.inside for p in result.via_points)
            fd = third_difference_jerk(result.trajectory, scenario.sample_rate_hz)
            print(
                f"{name:10s} {label:28s} {result.initial_cost:8.4g} {result.cost:8.4g} "
                f"{result.evaluations:6d} {wall:7.1f} {'yes' if result.feasible else 'NO':>3s} "
                f"{'yes' if inside else 'NO':>3s} {fd / result.cost:13.4f}  "
                f"{result.stopped_by.value} / {moved(result, scenario)}",
                flush=True,
            )


if __name__ == "__main__":
    main()
