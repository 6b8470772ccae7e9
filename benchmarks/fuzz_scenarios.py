"""The long fuzz run: ≥ 10,000 mutated scenario files (tests/fuzz_cases.py), each loaded
with ``dr.load_scenario`` and, when accepted, its nominal path evaluated (paths of at
most ``--evaluate-max`` via-volumes), in a worker process with a 10 s timeout and a
3 GiB address-space limit (RLIMIT_AS). Prints the outcome table of the reliability
issue.

    .venv/bin/python benchmarks/fuzz_scenarios.py [--cases 10000] [--seed 13]

One worker by default (this machine has two shared cores); ``--workers`` for more.
"""

import argparse
import collections
import multiprocessing
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

TIMEOUT_S = 10.0
MEMORY_BYTES = 3 * 1024**3
OUTCOMES = [
    ("accepted", "accepted"),
    ("rejected", "rejected with a one-line DrakeRelaxError"),
    ("other", "rejected with another exception type"),
    ("multi-line", "message of several lines (or > 500 characters)"),
    ("warning", "a numpy RuntimeWarning before the rejection"),
    ("hang", f"no answer within {TIMEOUT_S:g} s"),
    ("memory", "memory blow-up (> 3 GiB: MemoryError)"),
    ("crash", "the worker process died (signal or abort)"),
    ("generator", "(the mutation generator itself failed)"),
]


def _worker(connection, seed, evaluate_max):
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BYTES, MEMORY_BYTES))
    import fuzz_cases

    import drakerelax  # noqa: F401  (imported before the first case is timed)

    connection.send("ready")
    while True:
        index = connection.recv()
        if index is None:
            return
        try:
            name, files = fuzz_cases.case(seed, index)
        except Exception as error:  # a bug of the generator, not of drakerelax
            connection.send(("generator", f"{type(error).__name__}: {error}"))
            continue
        try:
            with tempfile.TemporaryDirectory() as folder:
                outcome, detail = fuzz_cases.check_case(
                    folder, files, evaluate=_small(files, evaluate_max)
                )
        except MemoryError:
            outcome, detail = "memory", "MemoryError"
        connection.send((outcome, detail))


def _small(files, evaluate_max):
    """Evaluate only paths of a few hundred volumes: the fuzz is about input handling;
    a 10,000-volume path's evaluation is bounded but takes tens of seconds."""
    text = files["scenario.yaml"].decode("utf-8", "replace")
    return (
        text.count("truncated_cone") + text.count("pose_ball") + text.count("fixed_pose")
        <= evaluate_max
        and "step_deg: 0.0" not in text
        and "step_deg: 1.0e-" not in text
    )


class Worker:
    def __init__(self, seed, evaluate_max):
        self.connection, child = multiprocessing.Pipe()
        self.process = multiprocessing.get_context("spawn").Process(
            target=_worker, args=(child, seed, evaluate_max), daemon=True
        )
        self.process.start()
        if not self.connection.poll(120):
            raise RuntimeError("worker did not start")
        self.connection.recv()

    def run(self, index):
        self.connection.send(index)
        if self.connection.poll(TIMEOUT_S):
            try:
                return self.connection.recv()
            except EOFError:
                pass
        elif self.process.is_alive():
            self.stop()
            return "hang", f"case {index}"
        code = self.process.exitcode
        return "crash", f"exit code {code}"

    def stop(self):
        if self.process.is_alive():
            os.kill(self.process.pid, 9)
        self.process.join()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=13)
    parser.add_argument("--start", type=int, default=0)
    parser.add_argument("--evaluate-max", type=int, default=300)
    args = parser.parse_args()
    counts = collections.Counter()
    examples = collections.defaultdict(list)
    started = time.perf_counter()
    worker = Worker(args.seed, args.evaluate_max)
    slowest = (0.0, None)
    for index in range(args.start, args.start + args.cases):
        t0 = time.perf_counter()
        outcome, detail = worker.run(index)
        elapsed = time.perf_counter() - t0
        slowest = max(slowest, (elapsed, index))
        counts[outcome] += 1
        if outcome not in ("accepted", "rejected") and len(examples[outcome]) < 20:
            examples[outcome].append((index, detail))
        if outcome in ("hang", "crash", "memory"):
            worker.stop()
            worker = Worker(args.seed, args.evaluate_max)
        if (index + 1) % 1000 == 0:
            print(f"... {index + 1 - args.start} cases, {time.perf_counter() - started:.0f} s",
                  file=sys.stderr, flush=True)  # fmt: skip
    worker.connection.send(None)
    worker.stop()
    total = sum(counts.values())
    print(f"fuzz: {total:,} cases, seed {args.seed}, {time.perf_counter() - started:.0f} s; "
          f"slowest case {slowest[1]} ({slowest[0]:.1f} s)")  # fmt: skip
    print(f"{'outcome':<52} {'cases':>7}")
    for key, label in OUTCOMES:
        print(f"{label:<52} {counts[key]:>7,}")
    for key, found in examples.items():
        print(f"\n{key}:")
        for index, detail in found:
            print(f"  case {index}: {detail}")
    bad = sum(counts[k] for k in ("other", "multi-line", "warning", "hang", "memory", "crash"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
