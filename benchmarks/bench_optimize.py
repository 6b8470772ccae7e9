"""Benchmark of the full optimiser on the bundled C-arm case studies A and B.

Each run loads the scenario afresh and calls ``drakerelax.optimize(scenario,
iterations=N)`` (case A: the rubber-band search on the path; case B: the motion-law
search first, then the rubber band under the optimised law). Per run it prints the
wall time measured around the call (``time.perf_counter``, scenario loading excluded),
the number of evaluations and IK solves, evaluations per second, the time per sweep
(wall / iterations), the initial and final cost and the reduction; then the medians
over the runs. In case B the "initial" cost is that of the initial path under the
optimised law (where the rubber band starts; ``Result.initial_cost``), the wall time
and evaluations include the motion-law search, and the cost at the start of the law
search (the trapezoidal law sampled on its 11 nodes) and the overall reduction are
printed too. The first run of the process also pays one-off start-up costs (solver
set-up), so a short untimed warm-up run precedes the timed ones.

Target: case A, 10 iterations, in at most 10 s wall time.

Run::

    .venv/bin/python benchmarks/bench_optimize.py [--case A|B|both] [--repeats 3]
"""

import argparse
import statistics
import sys
import time

import drakerelax as dr

SCENARIOS = {"A": "carm_case_a", "B": "carm_case_b"}
#: Target wall time of case A with 10 iterations (s).
TARGET_A_S = 10.0


def run_once(name, iterations):
    scenario = dr.load_scenario(dr.bundled_scenario(name))
    t0 = time.perf_counter()
    result = dr.optimize(scenario, iterations=iterations)
    wall = time.perf_counter() - t0
    return wall, result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--case",
        choices=["A", "B", "both"],
        default="both",
        help="which case study to run (default: both)",
    )
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per case (default: 3)")
    parser.add_argument(
        "--iterations",
        type=int,
        default=10,
        help="sweeps over the via-volumes per run (default: 10)",
    )
    parser.add_argument(
        "--no-warmup", action="store_true", help="skip the untimed 1-iteration warm-up run"
    )
    args = parser.parse_args(argv)

    cases = ["A", "B"] if args.case == "both" else [args.case]
    if not args.no_warmup:
        run_once(SCENARIOS[cases[0]], 1)

    verdicts = []
    for case in cases:
        name = SCENARIOS[case]
        print(f"case {case} ({name}), iterations={args.iterations}, {args.repeats} run(s)")
        rows = []
        for r in range(args.repeats):
            wall, res = run_once(name, args.iterations)
            sweeps = res.iterations  # may be fewer than asked (min_step stop)
            reduction = 100.0 * (1.0 - res.cost / res.initial_cost)
            row = dict(
                wall=wall,
                evaluations=res.evaluations,
                ik=res.ik_solves,
                rate=res.evaluations / wall,
                sweep=wall / sweeps if sweeps else float("nan"),
                initial=res.initial_cost,
                final=res.cost,
                reduction=reduction,
            )
            rows.append(row)
            print(
                f"  run {r + 1}: wall {wall:.2f} s, {res.evaluations} evaluations "
                f"({res.ik_solves} IK solves), {row['rate']:.0f} evaluations/s, "
                f"{row['sweep']:.3f} s/sweep ({sweeps} sweeps, stopped by "
                f"{res.stopped_by}), cost {res.initial_cost:.4f} -> {res.cost:.4f} "
                f"{res.units} ({reduction:.1f} % reduction), "
                f"{'feasible' if res.feasibility.ok else 'INFEASIBLE'}"
            )
            if res.motion_law_history:
                start = res.motion_law_history[0]
                row["law_start"] = start
                row["overall"] = 100.0 * (1.0 - res.cost / start)
                print(
                    f"         motion-law search: {start:.4f} -> {res.initial_cost:.4f} "
                    f"{res.units} in {len(res.motion_law_history) - 1} sweeps; overall "
                    f"{start:.4f} -> {res.cost:.4f} ({row['overall']:.1f} % reduction)"
                )
        med = {k: statistics.median(row[k] for row in rows) for k in rows[0]}
        print(
            f"  median: wall {med['wall']:.2f} s, {med['evaluations']:.0f} evaluations, "
            f"{med['rate']:.0f} evaluations/s, {med['sweep']:.3f} s/sweep, "
            f"cost {med['initial']:.4f} -> {med['final']:.4f} "
            f"({med['reduction']:.1f} % reduction)"
        )
        if "law_start" in med:
            print(
                f"          overall from the law search's start {med['law_start']:.4f} "
                f"-> {med['final']:.4f} ({med['overall']:.1f} % reduction)"
            )
        if case == "A":
            if args.iterations == 10:
                ok = med["wall"] <= TARGET_A_S
                verdicts.append(
                    f"target: case A, 10 iterations, wall <= {TARGET_A_S:g} s "
                    f"-> {'MET' if ok else 'NOT MET'} "
                    f"(median {med['wall']:.2f} s)"
                )
            else:
                verdicts.append(
                    f"target: case A <= {TARGET_A_S:g} s applies to 10 "
                    f"iterations; not judged for {args.iterations}"
                )
        print()
    for verdict in verdicts:
        print(verdict)
    return 0


if __name__ == "__main__":
    sys.exit(main())
