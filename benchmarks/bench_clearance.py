"""Benchmark of the clearance check inside the search, on the patient scenario.

The search evaluates a candidate (one via-point changed) with and without its clearance
check (``Evaluator.clearance``), blocked, after a warm-up (which also compiles the numba
kernel once); it prints the medians and the overhead ratio. Then the pieces: the
compiled interval bound, the numpy reference of the same bound, and the final check
(Drake's scene graph on every sample and at the via-points).

Target (issue 12): ≤ 25 % extra time per evaluation.

Run from the top of the checkout::

    .venv/bin/python benchmarks/bench_clearance.py [--repeats 60]
"""

import argparse
import statistics
import time

import drakerelax as dr


def median_ms(function, repeats):
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return 1e3 * statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=60)
    args = parser.parse_args()
    scenario = dr.load_scenario(dr.bundled_scenario("carm_patient"))
    evaluator = dr.Evaluator.of(scenario)
    check = evaluator.clearance
    base = evaluator.initial()
    candidates = []
    for i in range(len(scenario.volumes)):
        u = [u_k.copy() for u_k in base.u]
        u[i][1] += 0.01 if i % 2 else -0.01
        candidates.append(u)
    state = {"k": 0}

    def one():
        evaluator.evaluate(candidates[state["k"] % len(candidates)], base=base)
        state["k"] += 1

    for _ in range(10):
        one()
    with_check = median_ms(one, args.repeats)
    evaluator.clearance = None
    without = median_ms(one, args.repeats)
    evaluator.clearance = check
    samples = base.samples
    Q = samples.q[check.subsample(len(samples.t))]
    compiled = median_ms(lambda: check.model.interval_bounds_compiled(Q), args.repeats)
    numpy_ms = median_ms(lambda: check.model.interval_bounds(Q), max(5, args.repeats // 6))
    started = time.perf_counter()
    check.final_check(base.trajectory, scenario.sample_rate_hz, base.trajectory.via_times)
    final_s = time.perf_counter() - started
    model = check.model
    print(
        f"patient scenario: {len(model.radii)} robot spheres in {len(model._clusters)} "
        f"clusters, {len(model.obstacles)} obstacles, self-collision "
        f"{'on' if model.self_collision else 'off'}; search subsample every {check.stride} "
        f"samples ({len(Q)} of {len(samples.t)})"
    )
    print(
        f"evaluation, one via-point changed: {with_check:.2f} ms with the clearance check, "
        f"{without:.2f} ms without: +{100 * (with_check / without - 1):.0f} % "
        f"(target ≤ 25 %)"
    )
    print(
        f"interval bound: compiled {compiled:.2f} ms, numpy reference {numpy_ms:.2f} ms "
        f"({numpy_ms / compiled:.1f}×)"
    )
    print(f"final check (Drake, every sample + via-points): {final_s:.2f} s")


if __name__ == "__main__":
    main()
