"""Issue 22's redundancy coordinate: minimax on the two 7-joint fixtures of issue 21
(tests/redundant_arms.py), exact Jacobian against finite differences.

For each fixture, with the joint pinned (tolerance 0) and free, and each Jacobian:
cost, evaluations, Jacobians, and CPU time as a ratio to the reference Drake IK solve
(bench_pipeline.reference_solver, on case A, timed in the same run, in CPU time as
bench_jacobian.py does: those ratios do not depend on the load). Also one Jacobian of
each kind at the fixture's start, in evaluations' CPU time. Each run is repeated
(REPEATS) and its CPU time is the median. The budgets are issue 21's
(the tilting stand 300 evaluations, the forearm yaw 120), then the default (4,000: to
minimax's own stop).

Run: ``PYTHONPATH=. python benchmarks/bench_redundancy_jacobian.py``.
"""

import itertools
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))
from bench_jacobian import cpu_ms  # noqa: E402
from bench_pipeline import reference_solver  # noqa: E402
from redundant_arms import redundant_scenario  # noqa: E402

import drakerelax as dr  # noqa: E402
from drakerelax.scenario import MinimaxSettings  # noqa: E402
from drakerelax.search.core import Run  # noqa: E402
from drakerelax.search.minimax import _Minimax  # noqa: E402
from drakerelax.search.parameter_sets import StepSpace  # noqa: E402

FIXTURES = [
    ("tilting stand (closed form)", dict(kind="stand", joint="tilt", base_frame="stand"), 8, 300),
    (
        "forearm yaw (Drake IK pinned)",
        dict(kind="yaw", joint="yaw", base_frame="base_link", cones=4),
        5,
        120,
    ),
]
#: Runs of each minimax (its CPU time is their median).
REPEATS = 3


def jacobian_cpu(scenario):
    """CPU ms of one evaluation and of one Jacobian of each kind, at the start."""
    evaluator = dr.Evaluator.of(scenario)
    base = evaluator.initial()
    u0 = base.u

    def one(k):
        u = [x.copy() for x in u0]
        i = k % len(u)
        u[i] = scenario.volumes[i].project(u[i] + (1e-3 if (k // len(u)) % 2 == 0 else -1e-3))
        evaluator.evaluate(u, base=base)

    one_cpu = cpu_ms(one, 60)
    out = {}
    for jacobian in ("analytic", "finite_difference"):
        settings = MinimaxSettings(jacobian=jacobian)
        search = _Minimax(evaluator, Run(base), settings, StepSpace(evaluator.volumes), None)
        search.jacobian(base)  # (compiles, caches)
        out[jacobian] = cpu_ms(lambda k, s=search: s.jacobian(base), 5)
    return one_cpu, out


def main():
    case_a = dr.load_scenario(dr.bundled_scenario("carm_case_a"))
    base = dr.Evaluator.of(case_a).initial()
    reference = reference_solver(case_a, base)
    cpu_ms(reference, 30)  # warm
    ref_cpu = cpu_ms(reference, 300)
    print(f"CPU: reference solve {ref_cpu:.3f} ms")
    with tempfile.TemporaryDirectory() as tmp:
        for title, spec, tolerance, budget in FIXTURES:
            free = redundant_scenario(Path(tmp), tolerance_deg=tolerance, **spec)
            one_cpu, jac = jacobian_cpu(free)
            n = StepSpace(free.volumes).n
            print(
                f"{title}, free: one evaluation {one_cpu:.2f} ms CPU = {one_cpu / ref_cpu:.1f}"
                f" ref; one Jacobian ({n} columns): analytic {jac['analytic']:.1f} ms ="
                f" {jac['analytic'] / one_cpu:.1f} evaluations, finite differences"
                f" {jac['finite_difference']:.1f} ms = {jac['finite_difference'] / one_cpu:.1f}"
                " evaluations"
            )
            for band, limit, jacobian in itertools.product(
                (0, tolerance), (budget, None), ("analytic", "finite_difference")
            ):
                times = []
                for _ in range(REPEATS):  # (the same result each time: a median CPU time)
                    scenario = redundant_scenario(Path(tmp), tolerance_deg=band, **spec)
                    c0 = time.process_time()
                    result = dr.optimize(
                        scenario, "minimax", max_evaluations=limit, jacobian=jacobian
                    )
                    times.append((time.process_time() - c0) * 1e3)
                cpu = statistics.median(times)
                notes = [n for n in result.notes if "finite-difference" in n]
                limit = limit or (scenario.optimizer.minimax or MinimaxSettings()).max_evaluations
                print(
                    f"  {'pinned' if band == 0 else f'free ±{band}°'} [{jacobian}],"
                    f" max_evaluations {limit}: {result.initial_cost:.4g} ->"
                    f" {result.cost:.4g} in {result.evaluations} evaluations +"
                    f" {result.jacobians} Jacobians, {result.iterations} iterations,"
                    f" CPU {cpu:.0f} ms = {cpu / ref_cpu:.0f} ref;"
                    f" {result.stopped_by.value}; feasible {result.feasible}"
                    + (f"; {notes}" if notes else "")
                )


if __name__ == "__main__":
    main()
