"""Issue 24's figures: default ``minimax`` and default ``global`` (basin hopping, 60k
evaluations) on cases A, B, C and the patient case P, against the best cost known.

For each task and method: the cost, the evaluations and analytic Jacobians spent (the
budget counts a Jacobian as 8 evaluations), the stop reason, the wall and CPU time of
this process, and the ratio to the best known (targets: minimax ≤ 1.25, global ≤ 1.05).
Each result's max jerk is re-derived on a 20 kHz grid (every re-spline piece holds
samples there; DESIGN.md: refining a resolution must leave the cost within 1 %), and by
third differences of its positions at 250 Hz; its feasibility is printed.

Run: ``PYTHONPATH=. python benchmarks/bench_global.py [--only A B] [--methods minimax]``
(global takes 5–20 minutes a task on one core).
"""

import argparse
import sys
import time
from pathlib import Path

import drakerelax as dr

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from small_case import third_difference_jerk  # noqa: E402

#: The best costs known (issue 24), rad/s³.
BEST_KNOWN = {"A": 0.2049, "B": 3.195, "C": 0.1588, "P": 0.7832}
SCENARIOS = {
    "A": "carm_case_a",
    "B": "carm_case_b",
    "C": "carm_case_c",
    "P": "carm_patient",
}


def run(name, method, time_budget_s=None):
    scenario = dr.load_scenario(dr.bundled_scenario(SCENARIOS[name]))
    wall, cpu = time.perf_counter(), time.process_time()
    result = dr.optimize(scenario, method=method, time_budget_s=time_budget_s)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    rederived = third_difference_jerk(result.trajectory, 250.0)
    dense = float(abs(result.trajectory.sample(20_000.0).qddd).max())
    used = result.evaluations + 8 * result.jacobians
    print(
        f"{name} {method:8s} {result.initial_cost:8.4f} -> {result.cost:.5g}"
        f" ({result.cost / BEST_KNOWN[name]:.3f}x best known {BEST_KNOWN[name]})"
        f" | {result.evaluations} evaluations + {result.jacobians} Jacobians = {used} budget"
        f" | {wall:.1f} s wall, {cpu:.1f} s CPU | {result.stopped_by.value}"
        f" | feasible {result.feasibility.ok} | jerk at 20 kHz {dense:.5g}"
        f" ({dense / result.cost:.4f}x), third differences {rederived:.5g}",
        flush=True,
    )
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=list(SCENARIOS), choices=list(SCENARIOS))
    parser.add_argument("--methods", nargs="*", default=["minimax", "global"])
    parser.add_argument("--time-budget", type=float, default=None, help="s, per run")
    args = parser.parse_args()
    for name in args.only:
        for method in args.methods:
            run(name, method, args.time_budget)


if __name__ == "__main__":
    main()
