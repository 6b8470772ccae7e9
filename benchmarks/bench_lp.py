"""minimax's epigraph LPs: DAQP as a dense proximal QP (the default) against HiGHS's
simplex from its last basis (``minimax.lp_solver``), on the bundled cases.

Per scenario and solver: the result (cost, evaluations + Jacobians, SLP iterations),
the run's CPU time, and the CPU time inside the LP solves (and their count, and how
many DAQP handed to HiGHS). CPU time of this process, so other work on the machine
does not count.

Run: ``PYTHONPATH=. python benchmarks/bench_lp.py [--only carm_case_a ...]``.
"""

import argparse
import dataclasses
import time

import drakerelax as dr
from drakerelax.scenario import MinimaxSettings
from drakerelax.search.proximal_lp import ProximalLP
from drakerelax.search.warm_lp import WarmLP

SCENARIOS = ["carm_case_a", "carm_case_b", "carm_case_c", "carm_patient"]


class SolveTimer:
    """CPU time and count of every ``solve`` of the LP classes while it is entered (a
    DAQP solve that HiGHS takes over counts once, with both times)."""

    def __enter__(self):
        self.cpu, self.solves, self.fallbacks, self._depth = 0.0, 0, 0, 0
        self._originals = {cls: cls.solve for cls in (ProximalLP, WarmLP)}
        for cls, solve in self._originals.items():
            cls.solve = self._timed(solve)
        return self

    def _timed(self, solve):
        def timed(lp):
            self._depth += 1
            start, fallbacks = time.process_time(), getattr(lp, "fallbacks", 0)
            try:
                return solve(lp)
            finally:
                self._depth -= 1
                if self._depth == 0:
                    self.cpu += time.process_time() - start
                    self.solves += 1
                    self.fallbacks += getattr(lp, "fallbacks", 0) - fallbacks

        return timed

    def __exit__(self, *exc):
        for cls, solve in self._originals.items():
            cls.solve = solve


def run(name, solver):
    scenario = dr.load_scenario(dr.bundled_scenario(name))
    settings = scenario.optimizer.minimax or MinimaxSettings()
    scenario.optimizer.minimax = dataclasses.replace(settings, lp_solver=solver)
    with SolveTimer() as lps:
        start = time.process_time()
        result = dr.optimize(scenario, "minimax")
        cpu = time.process_time() - start
    return result, cpu, lps


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--only", nargs="*", default=SCENARIOS)
    args = parser.parse_args()
    print(
        "| scenario | LP solver | cost | evaluations + Jacobians | iterations | CPU s"
        " | LPs: CPU s (solves, to HiGHS) |"
    )
    print("|---|---|---|---|---|---|---|")
    for name in args.only:
        for solver in ("daqp", "highs"):
            result, cpu, lps = run(name, solver)
            print(
                f"| {name} | {solver} | {result.cost:.5g} | {result.evaluations} +"
                f" {result.jacobians} | {result.iterations} | {cpu:.2f} |"
                f" {lps.cpu:.2f} ({lps.solves}, {lps.fallbacks}) |",
                flush=True,
            )


if __name__ == "__main__":
    main()
