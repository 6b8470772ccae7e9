"""The fuzz suite (reliability issue): mutated bundled scenarios and a small pose-ball
scenario (tests/fuzz_cases.py), derandomised so CI is reproducible. Every case must be
accepted or rejected with a one-line DrakeRelaxError, with no numpy warning before a
rejection. The long run (≥ 10,000 cases, with timeouts and a memory limit) is
benchmarks/fuzz_scenarios.py."""

import random

import fuzz_cases
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

#: Cases of the normal test run; 1 in EVALUATE_EVERY accepted ones is also evaluated.
CASES = 2000
EVALUATE_EVERY = 4
_counter = {"accepted": 0}


@settings(
    max_examples=CASES,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=list(HealthCheck),
)
@given(seed=st.integers(min_value=0, max_value=2**63))
def test_mutated_scenarios_are_accepted_or_rejected_in_one_line(tmp_path_factory, seed):
    name, files = fuzz_cases.mutate(random.Random(seed))
    folder = tmp_path_factory.mktemp("case")
    evaluate = _counter["accepted"] % EVALUATE_EVERY == 0 and _cheap(files)
    outcome, detail = fuzz_cases.check_case(folder, files, evaluate=evaluate)
    if outcome == "accepted":
        _counter["accepted"] += 1
    assert outcome in ("accepted", "rejected"), f"{name} (seed {seed}): {outcome}: {detail}"


def _cheap(files):
    text = files["scenario.yaml"].decode("utf-8", "replace")
    return len(text) < 20_000 and "step_deg: 0.0" not in text


@pytest.mark.parametrize("name", fuzz_cases.NAMES)
def test_every_fuzz_base_is_accepted(tmp_path, name):
    files = {"scenario.yaml": fuzz_cases.BASES[name].encode()}
    assert fuzz_cases.check_case(tmp_path, files)[0] == "accepted"
