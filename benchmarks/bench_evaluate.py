"""Benchmark of one optimiser evaluation on the bundled C-arm arc (case A, 21 volumes).

The rubber-band search changes one via-point at a time, so the evaluation that matters
is ``Evaluator.evaluate(u, base=base)`` with exactly one volume's parameters changed:
one IK solve, then the trajectory build, sampling, cost and limit check over the whole
path. This script times that call, cycling the changed via-point over all 21 volumes
and alternating the change of its second parameter (an approach-axis angle) between
+delta and -delta, and then times each stage on its own:

* the single IK solve (``drakerelax.robot.ik.solve_via_point``, warm-started like the
  evaluator does, from the base solution at that via-point),
* ``drakerelax.trajectory.build_trajectory`` on ``base.q``,
* ``JointTrajectory.sample`` at the scenario's rate (250 Hz),
* the cost (``scenario.cost``, max joint jerk),
* ``drakerelax.check.limits.check_limits``.

The stages are timed in blocks by default (``--mode blocked``); timing them
interleaved with the evaluations (``--mode interleaved``) spreads background load
evenly but cools the caches and makes everything, the evaluation included, slower than
it is inside the optimiser (whose evaluations/s the blocked figure matches).

All times are wall-clock (``time.perf_counter``) after a warm-up; medians are the
headline since the machine may be shared and noisy.

Run::

    .venv/bin/python benchmarks/bench_evaluate.py [--repeats 300] [--delta 0.01]
"""

import argparse
import statistics
import sys
import time

import numpy as np

import drakerelax as dr
from drakerelax.check.limits import check_limits
from drakerelax.evaluation.evaluator import Evaluator
from drakerelax.robot.ik import solve_via_point
from drakerelax.trajectory import build_trajectory

#: Target median time of one evaluation with one via-point changed (ms).
TARGET_MS = 5.0


def percentile(values, p):
    return float(np.percentile(np.asarray(values, float), p))


def perturbed(base, i, delta):
    """base.u with parameter 1 of volume i changed by delta (the brief's u[i][1] += δ)."""
    u = [x.copy() for x in base.u]
    u[i][1] += delta
    return u


def summary(label, times):
    return (
        f"{label}: median {statistics.median(times):.3f} ms, "
        f"p10 {percentile(times, 10):.3f}, p90 {percentile(times, 90):.3f} [ms] "
        f"(n = {len(times)})"
    )


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--scenario", default="carm_case_a", help="bundled scenario name (default: carm_case_a)"
    )
    parser.add_argument("--repeats", type=int, default=300, help="timed evaluations (default: 300)")
    parser.add_argument(
        "--warmup", type=int, default=42, help="untimed evaluations first (default: 42, two cycles)"
    )
    parser.add_argument(
        "--delta",
        type=float,
        default=0.01,
        help="change of the via-point's parameter 1, rad (default: 0.01)",
    )
    parser.add_argument(
        "--target-ms",
        type=float,
        default=TARGET_MS,
        help=f"target median per evaluation, ms (default: {TARGET_MS:g})",
    )
    parser.add_argument(
        "--mode",
        choices=["blocked", "interleaved"],
        default="blocked",
        help="blocked (default): all calls of one stage, then the next, "
        "as the optimiser calls evaluate back to back; interleaved: "
        "each round times the evaluation and then every stage once "
        "(background load falls on all alike, but the extra calls "
        "evict caches and inflate every figure by 1.2-1.6x here)",
    )
    args = parser.parse_args(argv)

    sc = dr.load_scenario(dr.bundled_scenario(args.scenario))
    ev = Evaluator.of(sc)
    t0 = time.perf_counter()
    base = ev.initial()
    initial_ms = (time.perf_counter() - t0) * 1e3
    n = len(sc.volumes)
    rate = sc.sample_rate_hz

    def case(k):
        """Via-point index and signed change for call k."""
        return k % n, (args.delta if k % 2 == 0 else -args.delta)

    print(
        f"scenario {sc.name}: {n} via-volumes, {sc.motion_law.duration:g} s, "
        f"{rate:g} Hz, cost {sc.cost_name}; initial evaluation (all {n} IK solves) "
        f"{initial_ms:.1f} ms, cost {base.cost:.6g} {sc.units}"
    )
    print(
        f"python {sys.version.split()[0]}, numpy {np.__version__}; "
        f"{args.repeats} timed calls after {args.warmup} warm-up calls, "
        f"delta ±{args.delta:g} rad on parameter 1, via-point cycling 0..{n - 1}; "
        f"stage order: {args.mode}"
    )

    # The timed evaluation includes building u (21 small array copies, a few µs), as
    # the optimiser does before each evaluation.
    failures = 0

    def evaluate(k):
        nonlocal failures
        i, d = case(k)
        try:
            ev.evaluate(perturbed(base, i, d), base=base)
        except dr.DrakeRelaxError:
            failures += 1

    def ik(k):
        i, d = case(k)
        solve_via_point(sc.robot, sc.volumes[i], perturbed(base, i, d)[i], base.q[i], i)

    trajectory = build_trajectory(sc.robot, base.q, sc.motion_law, rate)
    samples = trajectory.sample(rate)
    # Stage by stage, on the same cycle of via-points; see --mode for the order.
    stages = [
        ("evaluation", evaluate),
        ("IK solve (solve_via_point, one via-point)", ik),
        (
            "build_trajectory (base.q)",
            lambda k: build_trajectory(sc.robot, base.q, sc.motion_law, rate),
        ),
        (
            f"trajectory.sample({rate:g}) [{len(samples.t)} samples]",
            lambda k: trajectory.sample(rate),
        ),
        (f"cost ({sc.cost_name})", lambda k: sc.cost(samples)),
        ("check_limits", lambda k: check_limits(samples, sc.robot)),
    ]
    times = {label: [] for label, _ in stages}
    solves_before = ev.ik_solves
    if args.mode == "interleaved":
        order = [(k, stage) for k in range(args.warmup + args.repeats) for stage in stages]
    else:
        order = [(k, stage) for stage in stages for k in range(args.warmup + args.repeats)]
    for k, (label, fn) in order:
        t0 = time.perf_counter()
        fn(k)
        elapsed = (time.perf_counter() - t0) * 1e3
        if k >= args.warmup:
            times[label].append(elapsed)
    calls = args.warmup + args.repeats
    solves = ev.ik_solves - solves_before
    eval_times = times.pop("evaluation")
    med = statistics.median(eval_times)

    print()
    print(
        f"evaluation (one via-point changed): median {med:.2f} ms, "
        f"p10 {percentile(eval_times, 10):.2f}, p90 {percentile(eval_times, 90):.2f} "
        f"[ms]; {1e3 / med:.0f} evaluations/s "
        f"(IK solves per call: {solves / calls:.2f}; failed calls: {failures})"
    )
    print(f"breakdown (each stage timed on its own, {args.mode}):")
    total = 0.0
    for label, stage_times in times.items():
        m = statistics.median(stage_times)
        total += m
        print(f"  {summary(label, stage_times)}; {100 * m / med:.0f} % of the evaluation median")
    print(
        f"  sum of stage medians {total:.3f} ms; not attributed to a stage "
        f"(evaluation median - sum) {med - total:.3f} ms"
    )
    verdict = "MET" if med <= args.target_ms else "NOT MET"
    print()
    print(
        f"target: median evaluation <= {args.target_ms:g} ms -> {verdict} "
        f"(median {med:.2f} ms, {med / args.target_ms:.2f}x the target)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
