"""Batch runs: many optimisations as Dask tasks, on this machine or a cluster.

``batch(["a.yaml", "sweep.yaml"], "out/")`` turns every scenario file -- or, for a file
with a ``sweep:``, every value of its swept key -- into one task, runs the tasks on a
``distributed.LocalCluster`` (one single-threaded worker process per core; no dashboard
unless asked) or on an existing cluster given by its scheduler's address, and writes

* ``DIR/<task>/``: ``scenario.yaml`` (the task's own scenario, the swept value filled
  in) and the usual ``summary.json``, ``trajectory.csv``, ``via_points.json``;
* ``DIR/batch.csv`` and ``DIR/batch.html``: one row per task (a table, and a plot of the
  cost against the swept parameter), self-contained.

A task ships its scenario as YAML text and rebuilds it in the worker (Drake objects do
not pickle); the worker returns the files' texts and this process writes them, so the
workers need no shared file system -- only the same drakerelax, and the files a
relative ``robot.model`` names at the same path. A task that fails records its one-line
error in the summary and the others go on. A task whose folder already holds a complete
``summary.json`` is finished and skipped, so re-running the same command resumes. On
Ctrl-C the pending tasks are cancelled, the finished ones are kept and summarised, and
the client (and a cluster started here) is closed.
"""

import json
import math
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

from drakerelax.batch.summary import write_summaries
from drakerelax.errors import DrakeRelaxError
from drakerelax.io import recover, write_set
from drakerelax.limits import one_line


@dataclass(frozen=True)
class Task:
    """One optimisation of a batch: its folder name, where it came from, its YAML."""

    name: str
    source: str  #: the scenario file
    parameter: str = ""  #: the swept key, if any
    value: str = ""  #: the swept value, as text
    text: str = ""  #: the task's scenario as YAML ("" when it could not be made)
    base_dir: str = "."
    error: str = ""  #: why the task could not be made (a bad file, a bad sweep)


@dataclass
class BatchResult:
    """What :func:`batch` returns: one row per task (the columns of :data:`COLUMNS`)."""

    out: Path
    rows: list
    wall_time_s: float = 0.0
    interrupted: bool = False
    workers: int = 0
    notes: list = field(default_factory=list)

    def count(self, status):
        return sum(row["status"] == status for row in self.rows)

    def line(self):
        return (
            f"batch: {len(self.rows)} tasks: {self.count('done')} done, "
            f"{self.count('skipped')} already finished, {self.count('error')} failed"
            + (f", {self.count('not run')} not run (interrupted)" if self.interrupted else "")
            + f"; {self.wall_time_s:.1f} s on {self.workers or 'no'} workers"
        )


def tasks_of(scenarios):
    """The tasks of scenario files (paths, bundled names), a sweep expanded: one per
    value. A file that cannot be read becomes a task carrying its error."""
    from drakerelax.scenario import dump_spec, load_spec, scenario_path
    from drakerelax.scenario.build import sweep_variants

    tasks, names = [], set()
    for source in scenarios:
        stem = Path(str(source)).stem or "scenario"
        try:
            path = scenario_path(source)
            spec = load_spec(path)
            variants = sweep_variants(spec)
            base_dir = str(path.resolve().parent)
        except DrakeRelaxError as error:
            tasks.append(Task(_unique(stem, names), str(source), error=one_line(error, 300)))
            continue
        for label, variant in variants:
            parameter, value = label.split("=", 1) if label else ("", "")
            name = _unique(_slug(variant.name + (f"_{parameter}={value}" if label else "")), names)
            tasks.append(Task(name, str(source), parameter, value, dump_spec(variant), base_dir))
    return tasks


def _slug(text):
    """A folder name: letters, digits and ``._=-``, at most 100 characters."""
    text = re.sub(r"[^A-Za-z0-9._=-]+", "_", text.replace("[", "").replace("]", "")).strip("._")
    return text[:100] or "task"


def _unique(name, names):
    candidate, k = name, 2
    while candidate in names:
        candidate, k = f"{name}_{k}", k + 1
    names.add(candidate)
    return candidate


def run_task(text, base_dir, method=None, iterations=None, time_budget_s=None):
    """Worker side of one task: build the scenario from its YAML, optimise it, render
    the three output files; returns ``{"files": {name: text}, "task_time_s"}`` or
    ``{"error": one line, "task_time_s"}``."""
    from drakerelax.io import strict_json
    from drakerelax.io.outputs import summary, trajectory_csv, via_points_json
    from drakerelax.scenario import dump_spec, parse_spec, scenario_from_yaml
    from drakerelax.search import optimize
    from drakerelax.search.placement import with_absolute_model

    started = time.perf_counter()
    try:
        scenario = scenario_from_yaml(text, base_dir)
        result = optimize(scenario, method, iterations=iterations, time_budget_s=time_budget_s)
        files = {
            "scenario.yaml": dump_spec(with_absolute_model(parse_spec(text), base_dir)),
            "trajectory.csv": trajectory_csv(result),
            "via_points.json": via_points_json(result),
            "summary.json": strict_json(summary(result)),
        }
    except DrakeRelaxError as error:
        return {"error": one_line(error, 300), "task_time_s": time.perf_counter() - started}
    return {"files": files, "task_time_s": time.perf_counter() - started}


def _warm():
    """Import what a task runs (Drake among it) in a worker before the first task."""
    import drakerelax.scenario.build  # noqa: F401
    import drakerelax.search.driver  # noqa: F401

    return os.getpid()


def finished_summary(folder):
    """The summary of a finished task (a complete summary.json in ``folder``), or None."""
    folder = Path(folder)
    path = folder / "summary.json"
    if not path.is_file():
        return None
    try:
        recover(folder)  # a set whose commit was interrupted is completed first
        data = json.loads(path.read_text())
    except (OSError, ValueError, DrakeRelaxError):
        return None
    return data if isinstance(data, dict) and "cost" in data else None


def _row(task, status, data=None, error="", task_time_s=math.nan):
    data = data or {}
    return {
        "task": task.name,
        "source": task.source,
        "parameter": task.parameter,
        "value": task.value,
        "status": status,
        "cost": data.get("cost", math.nan),
        "initial_cost": data.get("initial_cost", math.nan),
        "units": data.get("units", ""),
        "feasible": data.get("feasible", ""),
        "duration_s": data.get("duration_s", math.nan),
        "min_duration_s": data.get("min_duration_s", math.nan),
        "envelope_margin": data.get("envelope_margin", math.nan),
        "evaluations": data.get("evaluations", ""),
        "wall_time_s": data.get("wall_time_s", math.nan),
        "task_time_s": task_time_s,
        "error": error,
    }


class _Cluster:
    """The client of a batch: given, by address, or on a LocalCluster started here (and
    then closed here)."""

    def __init__(self, client=None, scheduler=None, workers=None, dashboard=False):
        from distributed import Client, LocalCluster

        self.cluster = None
        self.own_client = client is None
        if client is not None:
            self.client = client
        elif scheduler:
            self.client = Client(scheduler)
        else:
            self.cluster = LocalCluster(
                n_workers=workers or os.cpu_count() or 1,
                threads_per_worker=1,  # Drake's solvers and numpy: one task per core
                processes=True,
                dashboard_address=":8787" if dashboard else None,
            )
            self.client = Client(self.cluster)
        self.client.run(_warm)
        self.workers = len(self.client.scheduler_info().get("workers", {}))

    def close(self):
        if self.own_client:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def batch(
    scenarios,
    out,
    *,
    scheduler=None,
    workers=None,
    client=None,
    method=None,
    iterations=None,
    time_budget_s=None,
    dashboard=False,
    progress=None,
):
    """Run many scenarios as Dask tasks (module docstring).

    Parameters
    ----------
    scenarios : list of str or Path
        Scenario files or bundled names; a file with ``sweep:`` gives one task per value.
    out : str or Path
        Output folder: one sub-folder per task, ``batch.csv``, ``batch.html``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``).
    workers : int, optional
        Worker processes of the LocalCluster started otherwise (default: one per core).
    client : distributed.Client, optional
        An open client to use (left open).
    method, iterations, time_budget_s : optional
        As for :func:`drakerelax.optimize`, for every task.
    dashboard : bool
        Serve the LocalCluster's dashboard on :8787 (off by default).
    progress : callable, optional
        ``progress(row)`` after each task.

    Returns
    -------
    BatchResult
    """
    started = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tasks = tasks_of(scenarios)
    rows = {}
    pending = []
    for task in tasks:
        if task.error:
            rows[task.name] = _row(task, "error", error=task.error)
            continue
        data = finished_summary(out / task.name)
        if data is not None:
            rows[task.name] = _row(task, "skipped", data)
        else:
            pending.append(task)
    result = BatchResult(out, [], workers=0)
    cluster = None
    try:
        if pending:
            cluster = _Cluster(client, scheduler, workers, dashboard)
            result.workers = cluster.workers
            _run_pending(
                cluster.client, pending, out, rows, method, iterations, time_budget_s, progress
            )
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        if cluster is not None:
            cluster.close()
        for task in tasks:
            rows.setdefault(task.name, _row(task, "not run"))
        result.rows = [rows[task.name] for task in tasks]
        result.wall_time_s = time.perf_counter() - started
        write_summaries(result)
    return result


def _run_pending(client, pending, out, rows, method, iterations, time_budget_s, progress):
    from distributed import as_completed

    futures = {}
    for task in pending:
        future = client.submit(
            run_task, task.text, task.base_dir, method, iterations, time_budget_s, pure=False
        )
        futures[future] = task
    try:
        for future in as_completed(list(futures)):
            task = futures[future]
            try:
                outcome = future.result()
            except Exception as error:  # a worker lost, an unexpected failure in the task
                outcome = {"error": one_line(f"{type(error).__name__}: {error}", 300)}
            if "files" in outcome:
                write_set(out / task.name, outcome["files"])
                data = json.loads(outcome["files"]["summary.json"])
                rows[task.name] = _row(task, "done", data, task_time_s=outcome["task_time_s"])
            else:
                rows[task.name] = _row(
                    task,
                    "error",
                    error=outcome["error"],
                    task_time_s=outcome.get("task_time_s", math.nan),
                )
            if progress:
                progress(rows[task.name])
    except KeyboardInterrupt:
        client.cancel([f for f in futures if not f.done()])
        raise
