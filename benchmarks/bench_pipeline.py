"""Issue 11's speed targets on case A, each also as a ratio to a Drake IK solve measured
in the same run (the issue's reference: ``InverseKinematics`` + SNOPT, the program
rebuilt for the solve, re-checked by forward kinematics; 0.97 ms when the targets were
set), so that a loaded machine does not decide:

* one evaluation with one via-point changed: ≤ 0.8 ms (≤ 0.82 reference solves);
* minimax's Jacobian of all 63 columns (one per via-volume coordinate): ≤ 25 ms (≤ 26);
* the whole ``drakerelax optimize carm_case_a`` process, rubber band: ≤ 2 s (≤ 2,062);
* case A with ``minimax`` to ≤ 0.35 rad/s³: ≤ 5 s (≤ 5,155);
* the cost of a rubber-band sweep for 11, 21, 41, 81 cones (O(n)).

Also the stages of one evaluation, and the 63 columns (+1e-3 each) through
``Evaluator.evaluate_many`` in chunks of 1, 4, 16, 64 candidates (all results kept), and
on a 2-thread and a 2-process executor. Medians, all in one run.

Run::

    .venv/bin/python benchmarks/bench_pipeline.py [--repeats 9] [--no-sweeps]
"""

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import drakerelax as dr
import drakerelax.robot.ik as ik_module
from drakerelax.scenario import MinimaxSettings
from drakerelax.search.core import Run
from drakerelax.search.minimax import _Minimax
from drakerelax.search.parameter_sets import StepSpace
from drakerelax.trajectory.builder import build_paths

_WORKER = {}
#: The issue's figures: its reference solve and targets (ms).
REFERENCE_MS, TARGETS_MS = (
    0.97,
    {"one": 0.8, "jacobian": 25.0, "process": 2000.0, "minimax": 5000.0},
)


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


def reference_solver(scenario, base):
    """One call of the issue's reference: Drake IK with SNOPT, the program built for the
    solve, the solution re-checked by FK against the volume, on the targets of the
    one-evaluation benchmark (via-point k % 21's tilt ±0.01 rad, warm-started from the
    base path)."""
    robot = dr.Robot("package://drakerelax/robots/carm_robot.urdf", "xray_source", ik="drake")

    def solve(k):
        i = k % len(scenario.volumes)
        volume, u = scenario.volumes[i], base.u[i].copy()
        u[1] += 0.01 if (k // len(scenario.volumes)) % 2 == 0 else -0.01
        q = ik_module._snopt_solve(robot, volume, volume.pose(u), base.q[i], i)
        assert not ik_module._why_not(robot, volume, q)

    return solve


def sandwiched_ms(fn, reference, count=300):
    """Median ms of ``fn`` over ``count`` calls in a row (as a search makes them), and of
    the reference over ``count`` calls before and as many after: a machine whose speed
    drifts (this one's varies by up to 1.7x) then weighs on both alike. (Alternating in
    short blocks instead evicts the caches and slowed the pipeline by 1.2-1.6x.)"""
    before = median_ms(reference, count)
    ms = median_ms(fn, count)
    after = median_ms(reference, count)
    return ms, statistics.mean([before, after])


def report(name, ms, reference_ms, target_key=None):
    line = f"{name}: {ms:.3f} ms = {ms / reference_ms:.2f} reference solves"
    if target_key:
        target = TARGETS_MS[target_key]
        ratio = target / REFERENCE_MS
        verdict = "met" if ms / reference_ms <= ratio else "missed"
        line += f" (target {target:g} ms = {ratio:.2f}: {verdict})"
    print(line)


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


def process_ms(repeats):
    """Median wall time of the whole ``drakerelax optimize`` process (rubber band)."""
    cli = Path(sys.executable).with_name("drakerelax")
    times = []
    with tempfile.TemporaryDirectory() as out:
        for _ in range(repeats):
            t0 = time.perf_counter()
            subprocess.run(
                [cli, "optimize", "carm_case_a", "--method", "rubber_band", "--quiet"]
                + ["--out", out],
                check=True,
                capture_output=True,
            )
            times.append((time.perf_counter() - t0) * 1e3)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import drakerelax"], check=True)
        imports = (time.perf_counter() - t0) * 1e3
    return statistics.median(times), imports


def stages(ev, base, sc, repeats=300):
    """Median ms of each stage of an evaluation with via-point 5's tilt changed."""
    u = [x.copy() for x in base.u]
    u[5][1] += 0.01
    q = ev.solve_ik(u, base)
    law = sc.motion_law
    _, values = ev.law_grid(law)
    paths = build_paths(sc.robot, q[None], law.duration, sc.sample_rate_hz)
    calls = {
        "IK (solve_via_point, one via-point)": lambda k: dr.solve_via_point(
            sc.robot, sc.volumes[5], u[5], base.q[5], 5
        ),
        "build_paths (dense spline, FK, arc length, re-spline)": lambda k: build_paths(
            sc.robot, q[None], law.duration, sc.sample_rate_hz
        ),
        "sampling (chain rule, extrema)": lambda k: paths.sample(values),
    }
    return {name: median_ms(fn, repeats) for name, fn in calls.items()}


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
        u[k % len(u)][1] += 0.01 if (k // len(u)) % 2 == 0 else -0.01
        ev.evaluate(u, base=base)

    reference = reference_solver(sc, base)
    median_ms(one, 42)
    median_ms(reference, 42)
    one_ms, ref = sandwiched_ms(one, reference)
    print(f"reference, Drake IK + SNOPT (program per solve) + FK check: {ref:.3f} ms")
    report("one evaluation, one via-point changed (median of 300)", one_ms, ref, "one")
    for name, ms in stages(ev, base, sc).items():
        print(f"  {name}: {ms:.3f} ms")
    us = columns(base)
    r = args.repeats
    seq = median_ms(lambda k: [ev.evaluate(u, base=base) for u in us], r)
    print(f"{len(us)} Jacobian columns, one by one: {seq:.1f} ms")
    default_chunk = ev.chunk
    for chunk in (1, 4, 16, 64):
        ev.chunk = chunk
        t = median_ms(lambda k: ev.evaluate_many(us, base, return_exceptions=True), r)
        print(f"  evaluate_many, chunk {chunk}: {t:.1f} ms ({t / seq:.2f}x one by one)")
    ev.chunk = default_chunk
    search = _Minimax(ev, Run(base), MinimaxSettings(), StepSpace(ev.volumes), None)
    search.jacobian(base)
    t = median_ms(lambda k: search.jacobian(base), r)
    report(f"minimax's Jacobian of the {len(us)} columns (jacobian())", t, ref, "jacobian")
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

    ms, imports = process_ms(3)
    report(
        "drakerelax optimize carm_case_a --method rubber_band (process, median of 3)",
        ms,
        ref,
        "process",
    )
    print(f"  of which python -c 'import drakerelax' alone: {imports:.0f} ms")
    t0 = time.perf_counter()
    result = dr.optimize(dr.load_scenario(dr.bundled_scenario("carm_case_a")), "minimax")
    ms = (time.perf_counter() - t0) * 1e3
    print(f"minimax on case A: {result.cost:.4f} rad/s^3 in {result.evaluations} evaluations")
    report("  its wall time (in-process, scenario loaded)", ms, ref, "minimax")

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
