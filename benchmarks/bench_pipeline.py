"""Benchmark of the evaluation pipeline on case A: one evaluation with one via-point
changed, a Jacobian's 63 columns (one per via-volume coordinate, +1e-3) evaluated one by
one, in one ``Evaluator.evaluate_many`` call, and on a 2-thread / 2-process executor,
and the cost of a rubber-band sweep for 11, 21, 41, 81 cones. Medians, all in one run.

Run::

    .venv/bin/python benchmarks/bench_pipeline.py [--repeats 9]
"""

import argparse
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import drakerelax as dr

_WORKER = {}


def median_ms(fn, repeats):
    times = []
    for k in range(repeats):
        t0 = time.perf_counter()
        fn(k)
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def columns(base, h=1e-3):
    out = []
    for i, u_i in enumerate(base.u):
        for j in range(u_i.size):
            u = [x.copy() for x in base.u]
            u[i][j] += h
            out.append(u)
    return out


def _init_worker():
    sc = dr.load_scenario(dr.bundled_scenario("carm_case_a"))
    ev = dr.Evaluator.of(sc)
    _WORKER["ev"], _WORKER["base"] = ev, ev.initial()


def _costs_in_worker(us):
    ev, base = _WORKER["ev"], _WORKER["base"]
    return [(e.cost, e.samples.qddd) for e in ev.evaluate_many(us, base, return_exceptions=True)]


def sweep_cost(count, repeats):
    """Median wall time of one rubber-band sweep on an arc of ``count`` cones (ms)."""
    text = open(dr.bundled_scenario("carm_case_a")).read()
    step = 200.0 / (count - 1)
    text = text.replace("step_deg: 10", f"step_deg: {step:.12g}")
    sc = dr.scenario_from_yaml(text)
    assert len(sc.volumes) == count, len(sc.volumes)
    times = []
    for _ in range(repeats):
        sc = dr.scenario_from_yaml(text)
        t0 = time.perf_counter()
        result = dr.optimize(sc, "rubber_band", iterations=1)
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), result.evaluations


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--no-sweeps", action="store_true")
    args = parser.parse_args(argv)
    sc = dr.load_scenario(dr.bundled_scenario("carm_case_a"))
    ev = dr.Evaluator.of(sc)
    base = ev.initial()

    def one(k):
        u = [x.copy() for x in base.u]
        u[k % len(u)][1] += 0.01 if k % 2 == 0 else -0.01
        ev.evaluate(u, base=base)

    median_ms(one, 42)
    print(f"one evaluation, one via-point changed: {median_ms(one, 300):.3f} ms (median of 300)")
    us = columns(base)
    r = args.repeats
    seq = median_ms(lambda k: [ev.evaluate(u, base=base) for u in us], r)
    print(f"{len(us)} Jacobian columns, one by one: {seq:.1f} ms")
    for chunk in (1, 4, 16, 64):
        ev.chunk = chunk
        t = median_ms(lambda k: ev.evaluate_many(us, base, return_exceptions=True), r)
        print(f"  evaluate_many, chunk {chunk}: {t:.1f} ms ({t / seq:.2f}x one by one)")
    ev.chunk = 16
    halves = [us[: len(us) // 2], us[len(us) // 2 :]]
    with ThreadPoolExecutor(2) as pool:
        t = median_ms(
            lambda k: list(
                pool.map(lambda h: ev.evaluate_many(h, base, return_exceptions=True), halves)
            ),
            r,
        )
    print(f"  2 threads, evaluate_many on each half: {t:.1f} ms ({t / seq:.2f}x)")
    with ProcessPoolExecutor(2, initializer=_init_worker) as pool:
        list(pool.map(_costs_in_worker, halves))  # start-up
        t = median_ms(lambda k: list(pool.map(_costs_in_worker, halves)), r)
    print(f"  2 processes, costs and jerk back only: {t:.1f} ms ({t / seq:.2f}x)")
    if not args.no_sweeps:
        print("one rubber-band sweep (1 iteration, incl. initial path):")
        for count in (11, 21, 41, 81):
            ms, evaluations = sweep_cost(count, 3)
            print(
                f"  {count:3d} cones: {ms:7.0f} ms, {evaluations} evaluations, "
                f"{ms / count:.1f} ms per cone, {ms / evaluations:.2f} ms per evaluation"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
