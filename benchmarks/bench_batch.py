"""Batch overhead on a 2-worker LocalCluster: case-A-sized tasks (the bundled case A,
its own rubber-band method, 10 sweeps) run by ``drakerelax.batch``, against the tasks'
own run times measured inside the workers, and the same tasks run sequentially here.

    .venv/bin/python benchmarks/bench_batch.py [--tasks 4]

Overhead per task = (batch wall time × workers − Σ task times) / tasks, the cluster's
start excluded (printed apart); results must be identical to the sequential runs.
"""

import argparse
import tempfile
import time
from pathlib import Path

import drakerelax as dr
from drakerelax.batch import batch

SWEEP = "\nsweep: {key: motion_law.trapezoidal.duration, values: [%s]}\n"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--tasks", type=int, default=4)
    args = parser.parse_args()
    from distributed import Client, LocalCluster

    text = dr.bundled_scenario("carm_case_a").read_text()
    durations = [10.0 + 0.5 * k for k in range(args.tasks)]  # distinct tasks, same size
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "case_a_sweep.yaml"
        path.write_text(text + SWEEP % ", ".join(f"{d:g}" for d in durations))
        started = time.perf_counter()
        with (
            LocalCluster(
                n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
            ) as cluster,
            Client(cluster) as client,
        ):
            client.run(lambda: __import__("drakerelax") and None)
            start_s = time.perf_counter() - started
            result = batch([path], Path(folder) / "out", client=client)
        workers = 2
        task_s = [r["task_time_s"] for r in result.rows]
        overhead = (result.wall_time_s * workers - sum(task_s)) / len(task_s)
        mean = sum(task_s) / len(task_s)
        print(f"cluster start {start_s:.2f} s (once, not per task)")
        print(
            f"{len(task_s)} tasks on {workers} workers: batch {result.wall_time_s:.2f} s, "
            f"task run times {', '.join(f'{t:.2f}' for t in task_s)} s (mean {mean:.2f} s)"
        )
        print(f"overhead per task {overhead:.3f} s = {100 * overhead / mean:.1f} % of a task")
        identical = True
        for row in result.rows:
            folder_task = Path(folder) / "out" / row["task"]
            alone = dr.optimize(dr.load_scenario(folder_task / "scenario.yaml"))
            same = alone.trajectory_csv() == (folder_task / "trajectory.csv").read_text()
            identical &= same and alone.cost == row["cost"]
        print(f"results identical to sequential runs: {identical}")


if __name__ == "__main__":
    main()
