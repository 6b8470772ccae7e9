"""The long fuzz run of result folders: ≥ 10,000 corrupted copies of a small saved result
(tests/fuzz_results.py), each fed to ``check_result``, the report's ``assert_*`` methods,
``export`` (both formats) and, 1 in 20, the ``drakerelax check`` command, in a worker
process with a 10 s timeout and a 3 GiB address-space limit (RLIMIT_AS). Prints how
often each consumer rejected the folder in one line, found the defect, passed bad data
as ok, or failed otherwise (foreign exception, hang, memory blow-up, crash).

    .venv/bin/python benchmarks/fuzz_results.py [--cases 10000] [--seed 13]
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


def _worker(connection, seed):
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BYTES, MEMORY_BYTES))
    import shutil

    import fuzz_results

    root = Path(tempfile.mkdtemp(prefix="fuzz_results."))
    scenario, bases = fuzz_results.make_bases(root / "bases")
    connection.send("ready")
    while True:
        index = connection.recv()
        if index is None:
            shutil.rmtree(root, ignore_errors=True)
            return
        label, files, structural, file = fuzz_results.case(seed, index, bases)
        folder = root / f"case{index}"
        cli = root / "bases" / "scenario.yaml" if index % 20 == 0 else None
        try:
            outcomes = fuzz_results.run_case(scenario, folder, files, structural, file, cli)
        except MemoryError:
            outcomes = {"all": ("memory", "MemoryError")}
        shutil.rmtree(folder, ignore_errors=True)
        for suffix in (".ros2", ".urscript"):
            Path(str(folder) + suffix).unlink(missing_ok=True)
        connection.send((label, outcomes))


class Worker:
    def __init__(self, seed):
        self.connection, child = multiprocessing.Pipe()
        self.process = multiprocessing.get_context("spawn").Process(
            target=_worker, args=(child, seed), daemon=True
        )
        self.process.start()
        if not self.connection.poll(300):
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
            return f"case {index}", {"all": ("hang", f"no answer in {TIMEOUT_S:g} s")}
        return f"case {index}", {"all": ("crash", f"exit code {self.process.exitcode}")}

    def stop(self):
        if self.process.is_alive():
            os.kill(self.process.pid, 9)
        self.process.join()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=13)
    args = parser.parse_args()
    counts = collections.Counter()
    examples = collections.defaultdict(list)
    started = time.perf_counter()
    worker = Worker(args.seed)
    slowest = (0.0, None)
    for index in range(args.cases):
        t0 = time.perf_counter()
        label, outcomes = worker.run(index)
        slowest = max(slowest, (time.perf_counter() - t0, index))
        for consumer, (outcome, detail) in outcomes.items():
            counts[consumer, outcome] += 1
            if outcome in ("passed", "foreign", "hang", "memory", "crash"):
                if len(examples[outcome]) < 20:
                    examples[outcome].append(f"case {index} ({label}), {consumer}: {detail}")
        if "all" in outcomes:
            worker.stop()
            worker = Worker(args.seed)
        if (index + 1) % 1000 == 0:
            print(f"... {index + 1} cases, {time.perf_counter() - started:.0f} s",
                  file=sys.stderr, flush=True)  # fmt: skip
    worker.connection.send(None)
    worker.process.join(30)
    worker.stop()
    elapsed = time.perf_counter() - started
    print(f"fuzz of result folders: {args.cases:,} cases, seed {args.seed}, {elapsed:.0f} s; "
          f"slowest case {slowest[1]} ({slowest[0]:.2f} s)")  # fmt: skip
    consumers = sorted({c for c, _ in counts})
    kinds = ["rejected", "found", "exported", "passed", "foreign", "hang", "memory", "crash"]
    print(f"{'consumer':<16}" + "".join(f"{k:>10}" for k in kinds))
    for consumer in consumers:
        print(f"{consumer:<16}" + "".join(f"{counts[consumer, k]:>10,}" for k in kinds))
    for key, found in examples.items():
        print(f"\n{key}:")
        for line in found:
            print(f"  {line}")
    bad = sum(n for (c, k), n in counts.items() if k in kinds[3:])
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
