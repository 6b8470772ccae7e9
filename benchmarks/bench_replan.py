"""Issue 24's replan benchmark on case A: continue the previous result after a change of
the scenario, against a cold ``minimax`` run of the changed scenario.

The changes: the isocenter (every cone's apex) moved 5 mm, the cones' angle tolerance
halved, the duration +10 %. Each replan starts from the previous result (case A's default
``minimax`` result, computed first) under a time budget; its wall time (evaluator set-up,
search and the final checks; loading the changed scenario is not counted) is given as a
ratio to the Drake IK reference solve of benchmarks/bench_pipeline.py, timed in the same
run. Target: within 2 % of the cold run's cost in ≤ 200 reference solves.

Run::

    .venv/bin/python benchmarks/bench_replan.py [--budget-s 0.5]
"""

import argparse
import sys
import time
from pathlib import Path

import drakerelax as dr
from drakerelax.scenario import dump_spec, parse_spec, scenario_from_yaml

sys.path.insert(0, str(Path(__file__).parent))
from bench_pipeline import median_ms, reference_solver  # noqa: E402

TARGET_RATIO, TARGET_SOLVES = 1.02, 200


def changed(base_spec, change):
    spec = parse_spec(dump_spec(base_spec))
    arc = spec.path[0].cone_arc
    if change == "isocenter +5 mm":
        arc.isocenter = [arc.isocenter[0], arc.isocenter[1] + 0.005, arc.isocenter[2]]
    elif change == "angle tolerance / 2":
        arc.angle_tolerance_deg = arc.angle_tolerance_deg / 2
    elif change == "duration +10 %":
        law = spec.motion_law.trapezoidal
        law.duration = law.duration * 1.1
    return spec


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument(
        "--budgets-solves",
        type=float,
        nargs="+",
        default=[TARGET_SOLVES, 10 * TARGET_SOLVES],
        help="replan budgets, in reference solves",
    )
    args = parser.parse_args()
    base = dr.load_scenario("carm_case_a")
    base_dir = base.base_dir
    previous = dr.optimize(base, "minimax")
    print(f"previous: case A minimax {previous.cost:.4f} in {previous.evaluations} evaluations")
    initial = dr.Evaluator.of(base).initial()
    reference = reference_solver(base, initial)
    reference_ms = median_ms(reference, 200)
    print(f"reference Drake IK solve: {reference_ms:.3f} ms")
    print(
        "| change | cold cost | cold evals | cold s | budget (ref solves) | replan start | "
        "replan cost | replan evals | replan ms | ref solves | ÷ cold | met |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for change in ("isocenter +5 mm", "angle tolerance / 2", "duration +10 %"):
        scenario = scenario_from_yaml(dump_spec(changed(base.spec, change)), base_dir)
        t0 = time.perf_counter()
        cold = dr.optimize(scenario, "minimax")
        cold_s = time.perf_counter() - t0
        for budget in args.budgets_solves:
            scenario = scenario_from_yaml(dump_spec(changed(base.spec, change)), base_dir)
            t0 = time.perf_counter()
            warm = dr.replan(scenario, previous, time_budget_s=budget * reference_ms / 1e3)
            warm_ms = (time.perf_counter() - t0) * 1e3
            solves = warm_ms / reference_ms
            ratio = warm.cost / cold.cost
            met = ratio <= TARGET_RATIO and solves <= TARGET_SOLVES
            how = warm.notes[0].split("(")[1].split(")")[0] if warm.notes else ""
            print(
                f"| {change} | {cold.cost:.4f} | {cold.evaluations} | {cold_s:.1f} | "
                f"{budget:.0f} | {warm.initial_cost:.4f} ({how}) | {warm.cost:.4f} | "
                f"{warm.evaluations} | {warm_ms:.0f} | {solves:.0f} | {ratio:.3f} | "
                f"{'yes' if met else 'no'} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
