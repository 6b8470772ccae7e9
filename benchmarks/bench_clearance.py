"""Benchmark of the clearance check inside the search, on the patient scenario.

The search evaluates a candidate (one via-point changed) with and without its clearance
check (``Evaluator.clearance``), blocked, after a warm-up (which also compiles the numba
kernel once); it prints the medians and the overhead ratio. Then the pieces: the
compiled interval bound, the numpy reference of the same bound, and the final check
(Drake's scene graph on every sample and at the via-points).

Target (issue 12): ≤ 25 % extra time per evaluation.

``--search`` (issue 22): the patient case's whole minimax search, with the exact
clearance rows (``jacobian: analytic``, the default) and with forward differences: cost,
evaluations, Jacobians, wall and CPU time as ratios to the reference Drake IK solve
(bench_pipeline.reference_solver, timed in the same run, as bench_jacobian.py does); and
the clearance overhead, the same search's time with the clearance check against the
scenario with its clearance removed (target ≤ 50 %). The two searches do not take the
same steps (the margin shapes the path), so the overhead is also given per unit of
work: per evaluation, an exact Jacobian counted as ``JACOBIAN_EVALUATIONS``.

Run from the top of the checkout::

    PYTHONPATH=. /work/venv/bin/python benchmarks/bench_clearance.py [--repeats 60] [--search]
"""

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import drakerelax as dr


def median_ms(function, repeats):
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return 1e3 * statistics.median(times)


def search_figures():
    """The patient case's minimax, exact against differenced, with and without clearance."""
    sys.path.insert(0, str(Path(__file__).parent))
    from bench_jacobian import cpu_ms
    from bench_pipeline import median_ms as median_k_ms
    from bench_pipeline import reference_solver, sandwiched_ms

    from drakerelax.scenario import MinimaxSettings
    from drakerelax.search import driver
    from drakerelax.search.core import JACOBIAN_EVALUATIONS

    # The final checks (Drake's distances on every sample of the initial and the best
    # path) are timed apart: they are no part of the search, and only a run with
    # clearance makes them.
    final_check, final = driver._final_check, [0.0, 0.0]

    def timed_final_check(*args):
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            return final_check(*args)
        finally:
            final[0] += (time.perf_counter() - t0) * 1e3
            final[1] += (time.process_time() - c0) * 1e3

    driver._final_check = timed_final_check

    scenario = dr.load_scenario(dr.bundled_scenario("carm_patient"))
    reference = reference_solver(scenario, dr.Evaluator.of(scenario).initial())
    median_k_ms(reference, 42)
    _, ref = sandwiched_ms(reference, reference, 100)
    ref_cpu = cpu_ms(reference, 300)
    print(f"reference solve {ref:.3f} ms wall, {ref_cpu:.3f} ms CPU")
    runs = {}
    for jacobian in ("analytic", "finite_difference"):
        for clearance in (True, False):
            scenario = dr.load_scenario(dr.bundled_scenario("carm_patient"))
            settings = scenario.optimizer.minimax or MinimaxSettings()
            scenario.optimizer.minimax = dataclasses.replace(settings, jacobian=jacobian)
            if not clearance:
                scenario.clearance = None
            final[:] = [0.0, 0.0]
            t0, c0 = time.perf_counter(), time.process_time()
            result = dr.optimize(scenario, "minimax")
            wall = (time.perf_counter() - t0) * 1e3
            cpu = (time.process_time() - c0) * 1e3
            work = result.evaluations + JACOBIAN_EVALUATIONS * result.jacobians
            runs[jacobian, clearance] = (wall, cpu, work, wall - final[0], cpu - final[1])
            kept = (
                f"; clearance {1e3 * result.clearance.min_clearance_m:.1f} mm (Drake)"
                if result.clearance is not None
                else ""
            )
            print(
                f"P [{jacobian}, clearance {'on' if clearance else 'off'}]: "
                f"{result.initial_cost:.4g} -> {result.cost:.4g} in {result.evaluations} "
                f"evaluations + {result.jacobians} Jacobians, {result.iterations} iterations, "
                f"{wall:.0f} ms = {wall / ref:.0f} ref, CPU {cpu:.0f} ms = {cpu / ref_cpu:.0f} "
                f"ref (final checks {final[1]:.0f} ms CPU); feasible {result.feasible}{kept}; "
                f"{result.stopped_by.value}"
            )
    for jacobian in ("analytic", "finite_difference"):
        (wall, cpu, work, s_wall, s_cpu) = runs[jacobian, True]
        (wall0, cpu0, work0, s_wall0, s_cpu0) = runs[jacobian, False]
        print(
            f"clearance overhead [{jacobian}]: optimize() {100 * (wall / wall0 - 1):+.0f} % "
            f"wall, {100 * (cpu / cpu0 - 1):+.0f} % CPU; the search without the final "
            f"checks {100 * (s_wall / s_wall0 - 1):+.0f} % wall, "
            f"{100 * (s_cpu / s_cpu0 - 1):+.0f} % CPU (target <= 50 %); per unit of work "
            f"(an evaluation, a Jacobian as {JACOBIAN_EVALUATIONS}) "
            f"{100 * (s_cpu / work / (s_cpu0 / work0) - 1):+.0f} % CPU"
        )
    a, f = runs["analytic", True], runs["finite_difference", True]
    print(f"P with clearance, exact / differenced: wall {a[0] / f[0]:.2f}, CPU {a[1] / f[1]:.2f}")
    # As bench_jacobian.py's five runs of case A: one input changed by 1e-9 relative.
    costs = []
    from bench_jacobian import perturbed

    for change in ("none", "cone angle", "isocenter", "duration", "margin"):
        scenario = perturbed(change, "carm_patient")
        result = dr.optimize(scenario, "minimax")
        costs.append(result.cost)
        print(f"  P, {change} changed by 1e-9: {result.cost:.5f} (feasible {result.feasible})")
    spread = (max(costs) - min(costs)) / min(costs)
    print(f"five runs of P: spread {100 * spread:.2f} % (case A's target <= 2 %)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=60)
    parser.add_argument("--search", action="store_true", help="the whole search (issue 22)")
    args = parser.parse_args()
    if args.search:
        search_figures()
        return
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
    from drakerelax.check.clearance_tangents import ClearanceTangents
    from drakerelax.search.linear_model import CLEARANCE_BAND

    near = np.flatnonzero(base.clearance < CLEARANCE_BAND)
    tangents_ms = median_ms(lambda: ClearanceTangents(check, samples.q, near), args.repeats)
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
    print(
        f"exact clearance rows of minimax (issue 22), {near.size} intervals: "
        f"{tangents_ms:.2f} ms per linearisation (the bound with its active terms, the "
        f"centre Jacobians), besides the trajectory's tangents"
    )
    print(f"final check (Drake, every sample + via-points): {final_s:.2f} s")


if __name__ == "__main__":
    main()
