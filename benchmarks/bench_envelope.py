"""What the speed envelope (toppra) adds to a full case-A run.

``dr.optimize`` computes the envelope once, on the final result's path and on the
initial one, after the search. This script times full runs of ``dr.optimize(scenario,
iterations=N)`` (envelopes included) and, on each run's result, the two envelope calls
on their own (median of ``--calls`` repeats), and prints the envelope's share of the
run without it. Target: ≤ 10 %.

    .venv/bin/python benchmarks/bench_envelope.py [--repeats 3] [--iterations 10]
"""

import argparse
import statistics
import time

import drakerelax as dr
from drakerelax.check.envelope import trajectory_envelope


def envelope_seconds(result, robot, calls):
    times = []
    for _ in range(calls):
        started = time.perf_counter()
        for trajectory in (result.trajectory, result.initial_trajectory):
            trajectory_envelope(trajectory, robot.velocity_limits, robot.acceleration_limits)
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="full runs (default 3)")
    parser.add_argument("--iterations", type=int, default=10, help="sweeps (default 10)")
    parser.add_argument("--calls", type=int, default=5, help="envelope repeats per run")
    args = parser.parse_args()

    path = dr.bundled_scenario("carm_case_a")
    dr.optimize(dr.load_scenario(path), iterations=1)  # warm-up, untimed
    runs, envelopes = [], []
    for k in range(args.repeats):
        scenario = dr.load_scenario(path)
        started = time.perf_counter()
        result = dr.optimize(scenario, iterations=args.iterations)
        run = time.perf_counter() - started
        envelope = envelope_seconds(result, scenario.robot, args.calls)
        runs.append(run)
        envelopes.append(envelope)
        e, e0 = result.envelope, result.initial_envelope
        print(
            f"run {k + 1}: optimize {run:.3f} s (envelopes included), envelopes "
            f"{1e3 * envelope:.1f} ms; min_duration_s {e0.min_duration_s:.4f} → "
            f"{e.min_duration_s:.4f} s, envelope_margin {e0.margin:.4f} → {e.margin:.4f} "
            f"({e.law.limit} at t = {e.law.time_s:.3f} s)"
        )
    run, envelope = statistics.median(runs), statistics.median(envelopes)
    overhead = 100.0 * envelope / (run - envelope)
    print(
        f"median: optimize {run:.3f} s, envelopes (initial + final) {1e3 * envelope:.1f} ms "
        f"[{1e3 * envelope / 2:.1f} ms per call]"
    )
    print(
        f"envelope overhead: {overhead:.2f} % of a case-A run of {args.iterations} "
        f"iterations (target ≤ 10 %: {'met' if overhead <= 10 else 'NOT met'})"
    )


if __name__ == "__main__":
    main()
