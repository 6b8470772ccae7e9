"""Issue 22's figures: the exact Jacobian against finite differences, and minimax with it.

Every time is a ratio to the reference Drake IK solve timed in the same run
(bench_pipeline.reference_solver, sandwiched around the measurement):

* the full Jacobian of case A, analytic and finite-difference, in evaluations' time
  (one evaluation = one via-point changed, as a search makes them);
* case A minimax as a whole ``drakerelax optimize`` process, in reference solves;
* minimax's cost and counts on A, B, C, P and the UR5e seam (in-process);
* five runs of case A, each with one input changed by 1e-9 relative.

On a machine shared with other work the wall time of a long run is inflated by every
other process, that of a 1 ms call much less, so every figure is also given in CPU
time (this process's, or the child's for the whole process), against the reference's
CPU time: those ratios do not depend on the load.

Run: ``PYTHONPATH=. python benchmarks/bench_jacobian.py [--quick]``.
"""

import argparse
import dataclasses
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))
from bench_pipeline import median_ms, reference_solver, sandwiched_ms  # noqa: E402

import drakerelax as dr  # noqa: E402
from drakerelax.scenario import MinimaxSettings  # noqa: E402
from drakerelax.search.core import Run  # noqa: E402
from drakerelax.search.minimax import _Minimax  # noqa: E402
from drakerelax.search.parameter_sets import StepSpace  # noqa: E402


def with_jacobian(scenario, jacobian):
    settings = scenario.optimizer.minimax or MinimaxSettings()
    scenario.optimizer.minimax = dataclasses.replace(settings, jacobian=jacobian)
    return scenario


def process_ms(name):
    """Wall and CPU ms of a whole ``drakerelax optimize`` process."""
    cli = Path(sys.executable).with_name("drakerelax")
    with tempfile.TemporaryDirectory() as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(
            [cli, "optimize", name, "--method", "minimax", "--quiet", "--out", out],
            check=True,
            capture_output=True,
        )
        wall = (time.perf_counter() - t0) * 1e3
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime) * 1e3
        return wall, cpu


def cpu_ms(fn, repeats):
    """Mean CPU ms of ``fn`` over ``repeats`` calls."""
    t0 = time.process_time()
    for k in range(repeats):
        fn(k)
    return (time.process_time() - t0) * 1e3 / repeats


def perturbed(change, name="carm_case_a"):
    """A bundled scenario (case A) with one input changed by 1e-9 relative (the YAML
    values themselves): a cone angle, the isocenter, the duration or the clearance
    margin ("none": none)."""
    scenario = dr.load_scenario(dr.bundled_scenario(name))
    if change == "cone angle":
        v = scenario.volumes[3]
        v.angle_tolerance *= 1 + 1e-9
        v.lower[1:3], v.upper[1:3] = -v.angle_tolerance, v.angle_tolerance
    elif change == "isocenter":
        for v in scenario.volumes:
            v.apex = v.apex * (1 + 1e-9)
    elif change == "duration":
        law = scenario.motion_law
        scenario.motion_law = type(law)(
            law.duration * (1 + 1e-9), law.accel_fraction, law.values.size
        )
    elif change == "margin":
        scenario.clearance.min_distance *= 1 + 1e-9
    return scenario


def time_jacobian(ev, base, one, ref, jacobian, where):
    """Print search.jacobian(base)'s time, in evaluations of ``one`` interleaved with it."""
    settings = MinimaxSettings(jacobian=jacobian)
    search = _Minimax(ev, Run(base), settings, StepSpace(ev.volumes), None)
    model = search.jacobian(base)
    ratios, times = [], []
    for _r in range(15 if jacobian == "analytic" else 5):
        before = median_ms(one, 21)
        ms = median_ms(lambda k, s=search: s.jacobian(base), 1)
        after = median_ms(one, 21)
        ratios.append(ms / statistics.mean([before, after]))
        times.append(ms)
    ratio, ms = statistics.median(ratios), statistics.median(times)
    jac_cpu = cpu_ms(lambda k, s=search: s.jacobian(base), 10 if jacobian == "analytic" else 3)
    one_cpu = cpu_ms(one, 300)
    rows = "" if model.across is None else f", {model.across[1].shape[0]} rows off the grid"
    print(
        f"case A full Jacobian {where}{rows}, {jacobian}, CPU: {jac_cpu:.1f} ms ="
        f" {jac_cpu / one_cpu:.1f} evaluations (target analytic <= 8)"
    )
    print(
        f"case A full Jacobian {where}, {jacobian}: {ms:.1f} ms = {ratio:.1f} evaluations"
        f" (median of interleaved ratios; {min(ratios):.1f}-{max(ratios):.1f})"
        f" = {ms / ref:.1f} ref (target analytic <= 8 evaluations)"
    )


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="case A only")
    args = parser.parse_args()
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
    print(f"reference solve {ref:.3f} ms; one evaluation {one_ms:.3f} ms = {one_ms / ref:.2f} ref")
    ref_cpu = cpu_ms(reference, 300)
    one_cpu = cpu_ms(one, 300)
    print(f"CPU: reference solve {ref_cpu:.3f} ms; one evaluation {one_cpu:.3f} ms")
    # The machine's speed drifts (2 shared cores): each Jacobian is timed between two
    # blocks of evaluations, and the ratio is the median of those ratios.
    for jacobian in ("analytic", "finite_difference"):
        time_jacobian(ev, base, one, ref, jacobian, "at the initial path")
    # Where the search pays most: late in a run the jerk is flat, and ~14,000 rows off the
    # grid (neighbouring pieces, knots, breaks) come within ACROSS_FRACTION of the max.
    from drakerelax.search.minimax import minimax

    late, _ = minimax(ev, base, MinimaxSettings(iterations=60))
    time_jacobian(ev, late, one, ref, "analytic", "at minimax's 60th iterate")
    ms, cpu = process_ms("carm_case_a")
    print(
        f"case A minimax, whole process: {ms:.0f} ms = {ms / ref:.0f} ref; CPU {cpu:.0f} ms ="
        f" {cpu / ref_cpu:.0f} ref (target <= 3,500)"
    )
    names = (
        ["carm_case_a"]
        if args.quick
        else ["carm_case_a", "carm_case_b", "carm_case_c", "carm_patient", "seam"]
    )
    for name in names:
        if name == "seam":
            from test_jacobian import seam

            from drakerelax.search.minimax import minimax

            for jacobian in ("analytic", "finite_difference"):
                evaluator = seam(12)
                t0, c0 = time.perf_counter(), time.process_time()
                best, history = minimax(
                    evaluator, evaluator.initial(), MinimaxSettings(jacobian=jacobian)
                )
                ms = (time.perf_counter() - t0) * 1e3
                cpu = (time.process_time() - c0) * 1e3
                print(
                    f"seam (UR5e, 12 pose balls, Drake IK) [{jacobian}]: {history[0]:.4g} ->"
                    f" {best.cost:.4g} in {evaluator.evaluations} evaluations +"
                    f" {evaluator.jacobians} Jacobians, {ms:.0f} ms = {ms / ref:.0f} ref,"
                    f" CPU {cpu:.0f} ms = {cpu / ref_cpu:.0f} ref"
                )
            continue
        for jacobian in ("analytic", "finite_difference"):
            scenario = with_jacobian(dr.load_scenario(dr.bundled_scenario(name)), jacobian)
            t0, c0 = time.perf_counter(), time.process_time()
            result = dr.optimize(scenario, "minimax")
            ms = (time.perf_counter() - t0) * 1e3
            cpu = (time.process_time() - c0) * 1e3
            print(
                f"{name} [{jacobian}]: {result.initial_cost:.4g} -> {result.cost:.4g} in"
                f" {result.evaluations} evaluations + {result.jacobians} Jacobians,"
                f" {result.iterations} iterations, {ms:.0f} ms = {ms / ref:.0f} ref, CPU"
                f" {cpu:.0f} ms = {cpu / ref_cpu:.0f} ref; {result.stopped_by.value};"
                f" {result.notes}"
            )
    costs = []
    for change in ("none", "cone angle", "isocenter", "duration", "cone angle"):
        scenario = perturbed(change)
        if len(costs) == 4:
            scenario.volumes[10].angle_tolerance *= 1 - 2e-9  # another cone
        result = dr.optimize(scenario, "minimax")
        costs.append(result.cost)
        print(f"  case A, {change} changed by 1e-9: {result.cost:.5f}")
    spread = (max(costs) - min(costs)) / min(costs)
    print(f"five runs of case A: spread {100 * spread:.2f} % (target <= 2 %)")
    print(f"(median of the five {statistics.median(costs):.4f}; {np.round(costs, 4).tolist()})")


if __name__ == "__main__":
    main()
