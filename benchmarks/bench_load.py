"""Median wall time of the loader's bounded-work paths (tests/test_reliability.py bounds
the work of each; the seconds are measured here, never asserted):

- an alias bomb (9**12 nodes) rejected at ``MAX_YAML_NODES``;
- a ``cone_arc`` of 6e10 cones rejected before it is expanded;
- the largest accepted arc (``MAX_VOLUMES - 1`` cones) loaded.

Run from the checkout: ``.venv/bin/python benchmarks/bench_load.py [--repeats N]``
"""

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from small_case import small_carm_yaml  # noqa: E402

import drakerelax as dr  # noqa: E402
from drakerelax.limits import MAX_VOLUMES  # noqa: E402


def _bomb():
    text = '_l0: &l0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    for i in range(1, 12):
        text += f"_l{i}: &l{i} [" + ",".join([f"*l{i - 1}"] * 9) + "]\n"
    return text + "path: *l11\n"


def _median_s(load, text, repeats):
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        try:
            load(text)
        except dr.DrakeRelaxError:
            pass
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed loads per case")
    args = parser.parse_args()
    small = small_carm_yaml()
    dr.scenario_from_yaml(small)  # imports and the model warm

    with tempfile.TemporaryDirectory() as folder:

        def from_file(text):
            path = Path(folder) / "s.yaml"
            path.write_text(text)
            return dr.load_scenario(path)

        cases = {
            "alias bomb rejected": _bomb(),
            "6e10-cone arc rejected": small.replace("step_deg: 10", "step_deg: 1e-9"),
            f"{MAX_VOLUMES - 1:,}-cone arc loaded": small.replace(
                "step_deg: 10", f"step_deg: {60 / (MAX_VOLUMES - 2):.12f}"
            ),
        }
        for name, text in cases.items():
            print(f"{name:>28}: median {_median_s(from_file, text, args.repeats):.3f} s")


if __name__ == "__main__":
    main()
