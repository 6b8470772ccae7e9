"""The fuzz suite for result folders (reliability issue, third pass): one small saved
result corrupted 1,000 seeded ways (tests/fuzz_results.py), each folder fed to
``check_result`` (``drakerelax check`` and the plugin's fixture), the report's
``assert_*`` methods and ``export`` to both formats, and 1 in 20 to the ``drakerelax
check`` command itself. Every defect must be a one-line error naming the file or a
finding of the report: no foreign exception, no corrupted folder reported ok. The long
run (10,000 cases, in worker processes with a timeout and a memory limit) is
benchmarks/fuzz_results.py."""

import collections

import fuzz_results
import pytest

CASES = 1000
CLI_EVERY = 20
SEED = 2025


@pytest.fixture(scope="module")
def bases(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bases")
    scenario, files = fuzz_results.make_bases(folder)
    return scenario, files, folder / "scenario.yaml"


def test_the_uncorrupted_result_is_ok_everywhere(bases, tmp_path):
    scenario, files, scenario_file = bases
    outcomes = fuzz_results.run_case(scenario, tmp_path / "r", files["a"], False, "", scenario_file)
    assert outcomes["check"][0] == "passed", outcomes  # "passed": reported ok, as it should
    assert outcomes["plugin"][0] == "passed", outcomes
    assert outcomes["export ros2"][0] == "exported", outcomes
    # The base is the C-arm robot: no UR program for it, in one line (issue 21).
    assert outcomes["export urscript"][0] == "rejected", outcomes
    assert "not a UR arm" in outcomes["export urscript"][1]


def test_corrupted_result_folders_are_refused_in_one_line(bases, tmp_path):
    scenario, files, scenario_file = bases
    bad, counts = [], collections.Counter()
    for index in range(CASES):
        label, corrupted, structural, file = fuzz_results.case(SEED, index, files)
        outcomes = fuzz_results.run_case(
            scenario,
            tmp_path / f"case{index}",
            corrupted,
            structural,
            file,
            scenario_file if index % CLI_EVERY == 0 else None,
        )
        for consumer, (outcome, _) in outcomes.items():
            counts[consumer, outcome] += 1
        found = fuzz_results.bad_outcomes(outcomes)
        if found:
            bad.append(f"case {index} ({label}): {found}")
    assert not bad, f"{len(bad)} of {CASES} cases: " + "\n".join(bad[:15])
    assert counts["check", "found"] > 100 and counts["check", "rejected"] > 300, counts
