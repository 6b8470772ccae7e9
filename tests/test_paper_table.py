"""The paper's table does not drift: the rubber band on the bundled case A gives the
figures the README prints (its demo table, read from the README itself)."""

import re
from pathlib import Path

from small_case import third_difference_jerk

import drakerelax as dr

README = Path(__file__).parents[1] / "README.md"


def _readme_row(case, method):
    """(initial, final, evaluations) of a row of the README's demo table."""
    for line in README.read_text(encoding="utf-8").splitlines():
        cells = line.split()
        if cells[:2] == [case, method]:
            numbers = [c for c in cells[2:] if re.fullmatch(r"[0-9.]+", c)]
            return float(numbers[0]), float(numbers[1]), int(numbers[2])
    raise AssertionError(f"no row {case} {method} in the README's demo table")


def test_rubber_band_case_a_reproduces_the_readme_table():
    initial, final, evaluations = _readme_row("A", "rubber_band")
    scenario = dr.load_scenario(dr.bundled_scenario("carm_case_a"))
    assert scenario.optimizer.method == "rubber_band"
    result = dr.optimize(scenario)
    assert result.method == "rubber_band" and result.evaluations == evaluations
    assert f"{result.initial_cost:.4g}" == f"{initial:.4g}"
    assert f"{result.cost:.4g}" == f"{final:.4g}"
    # and the trajectory's max jerk is the cost, by third differences of its positions
    jerk = third_difference_jerk(result.trajectory, scenario.sample_rate_hz, 0.0)
    assert abs(jerk / result.cost - 1) < 0.01
