"""Running a batch's pending tasks on a Dask cluster: the cluster (given, by address, or
a LocalCluster started here), the submission, the results written as they come, the
per-task time limit, and a quiet interrupt.

Dask logs its own WARNING lines when a run is interrupted (workers closing, tasks
cancelled); a LocalCluster started here is silenced (``silence_logs``) and so is the
``distributed`` logger of this process while the batch runs, so that Ctrl-C prints only
drakerelax's own line.
"""

import contextlib
import json
import logging
import math
import os
import signal
import threading
import time
import warnings

from drakerelax.io import write_set
from drakerelax.limits import one_line

#: A task still running this long after its budget (s, beyond twice the budget) is
#: cancelled: the search stops itself at the budget, so only a stuck call gets here.
GRACE_S = 60.0


def _warm():
    """Import what a task runs (Drake among it) in a worker before the first task."""
    import drakerelax.scenario.build  # noqa: F401
    import drakerelax.search.driver  # noqa: F401

    return os.getpid()


@contextlib.contextmanager
def quiet_dask():
    """The ``distributed`` loggers of this process at ERROR for the block."""
    loggers = [logging.getLogger(name) for name in ("distributed", "tornado", "asyncio")]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


@contextlib.contextmanager
def _sigint_ignored():
    """SIGINT ignored for the block (child processes started in it inherit that: Python
    turns SIGINT into KeyboardInterrupt only where the parent left it alone)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


class Cluster:
    """The client of a batch: given, by address, or on a LocalCluster started here (and
    then closed here)."""

    def __init__(self, client=None, scheduler=None, workers=None, dashboard=False):
        from distributed import Client, LocalCluster

        self._quiet = quiet_dask()
        self._quiet.__enter__()
        self.cluster = None
        self.own_client = client is None
        if client is not None:
            self.client = client
        elif scheduler:
            self.client = Client(scheduler)
        else:
            # "Port 8787 is already in use" (another cluster's): a free port is taken. The
            # workers start with SIGINT ignored, so Ctrl-C (sent to the whole process
            # group) reaches only this process, which closes them; otherwise each one
            # prints its own KeyboardInterrupt traceback.
            with warnings.catch_warnings(), _sigint_ignored():
                warnings.filterwarnings("ignore", message="Port .* is already in use")
                self.cluster = LocalCluster(
                    n_workers=workers or os.cpu_count() or 1,
                    threads_per_worker=1,  # Drake's solvers and numpy: one task per core
                    processes=True,
                    dashboard_address=":8787" if dashboard else None,
                    silence_logs=logging.CRITICAL,
                )
            self.client = Client(self.cluster)
        self.client.run(_warm)
        self.workers = len(self.client.scheduler_info().get("workers", {}))

    def close(self):
        try:
            if self.own_client:
                self.client.close()
            if self.cluster is not None:
                self.cluster.close()
        finally:
            self._quiet.__exit__(None, None, None)


def run_pending(cluster, pending, out, rows, settings, task_time_budget_s, progress):
    """Submit ``pending`` (``(task, key)`` pairs) with ``settings`` (method, iterations,
    time budget), write each result into ``out / task.name`` as it comes, and fill
    ``rows``; a task past its limit becomes an error row."""
    from distributed import wait

    from drakerelax.batch.tasks import row_of, run_task

    client = cluster.client
    futures = {}
    for task, key in pending:
        future = client.submit(run_task, task.text, task.base_dir, *settings, key, pure=False)
        futures[future] = task
    limit = None if task_time_budget_s is None else 2 * task_time_budget_s + GRACE_S
    running_since = {}
    waiting = set(futures)
    try:
        while waiting:
            try:
                done, waiting = wait(list(waiting), timeout=1.0, return_when="FIRST_COMPLETED")
            except TimeoutError:  # nothing finished within the second: check the limits
                done = set()
            waiting = set(waiting)
            for future in done:
                task = futures[future]
                try:
                    outcome = future.result()
                except Exception as error:  # a worker lost, an unexpected failure
                    outcome = {"error": one_line(f"{type(error).__name__}: {error}", 300)}
                if "files" in outcome:
                    files = outcome["files"]
                    write_set(out / task.name, files)
                    data = json.loads(files["summary.json"])
                    rows[task.name] = row_of(task, "done", data, task_time_s=outcome["task_time_s"])
                else:
                    rows[task.name] = row_of(
                        task,
                        "error",
                        error=outcome["error"],
                        task_time_s=outcome.get("task_time_s", math.nan),
                    )
                if progress:
                    progress(rows[task.name])
            if limit is not None and waiting:
                for future in _late(cluster, waiting, running_since, limit):
                    task = futures[future]
                    waiting.discard(future)
                    rows[task.name] = row_of(
                        task,
                        "error",
                        error=f"still running {limit:g} s after it started "
                        f"(--task-time-budget {task_time_budget_s:g} s): cancelled",
                        task_time_s=time.monotonic() - running_since[future],
                    )
                    if progress:
                        progress(rows[task.name])
    except KeyboardInterrupt:
        client.cancel([f for f in futures if not f.done()])
        raise


def _late(cluster, waiting, running_since, limit):
    """The futures of ``waiting`` running longer than ``limit`` s, cancelled (and their
    workers restarted when the cluster is this batch's own)."""
    client = cluster.client
    now = time.monotonic()
    processing = client.processing()
    where = {key: worker for worker, keys in processing.items() for key in keys}
    for future in waiting:
        if future.key in where:
            running_since.setdefault(future, now)
    late = [f for f in waiting if f in running_since and now - running_since[f] > limit]
    if late:
        client.cancel(late)
        workers = sorted({where[f.key] for f in late if f.key in where})
        if cluster.cluster is not None:  # ours: a stuck task's thread ends with its worker
            with contextlib.suppress(Exception):
                client.restart_workers(workers)
    return late
