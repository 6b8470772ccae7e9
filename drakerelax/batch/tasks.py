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
error in the summary and the others go on; a bad value of a sweep is one error row
beside the good values' tasks. A task whose folder holds a complete ``summary.json``
and, in ``task.json``, the hash of the same scenario text, method and settings
(:func:`task_key`) is finished and skipped, so re-running the same command resumes and
a changed task runs again. ``task_time_budget_s`` limits each task
(:mod:`drakerelax.batch.running`). On Ctrl-C the pending tasks are cancelled, the
finished ones are kept and summarised, and the client (and a cluster started here) is
closed.
"""

import json
import math
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

from drakerelax.batch.summary import write_summaries
from drakerelax.errors import DrakeRelaxError
from drakerelax.io import recover
from drakerelax.limits import one_line

#: The file of a task's folder that records its :func:`task_key`.
TASK_FILE = "task.json"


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
        unreadable, unusable = [], []  # sweep values: not numbers; numbers the key refuses
        try:
            path = scenario_path(source)
            spec = load_spec(path, bad_sweep_values=unreadable)
            variants = sweep_variants(spec, errors=unusable)
            base_dir = str(path.resolve().parent)
        except DrakeRelaxError as error:
            tasks.append(Task(_unique(stem, names), str(source), error=one_line(error, 300)))
            continue
        for label, variant in variants:
            parameter, value = label.split("=", 1) if label else ("", "")
            name = _unique(_slug(variant.name + (f"_{parameter}={value}" if label else "")), names)
            tasks.append(Task(name, str(source), parameter, value, dump_spec(variant), base_dir))
        key = spec.sweep.key if spec.sweep else ""
        bad = [(f"{key}={text}", message) for _, text, message in unreadable] + unusable
        for label, message in bad:  # one error row per bad value, beside the good ones
            parameter, value = label.split("=", 1)
            name = _unique(_slug(f"{spec.name}_{label}"), names)
            tasks.append(Task(name, str(source), parameter, value, error=one_line(message, 300)))
    return tasks


def task_key(task, method=None, iterations=None, time_budget_s=None, task_time_budget_s=None):
    """What a task's result depends on, hashed: its scenario text (the swept value filled
    in, the model path made absolute by the worker), the method and the run settings.
    A finished folder is skipped only when its recorded key is this one."""
    import hashlib

    settings = json.dumps(
        {
            "scenario": task.text,
            "base_dir": task.base_dir,
            "method": method,
            "iterations": iterations,
            "time_budget_s": time_budget_s,
            "task_time_budget_s": task_time_budget_s,
        },
        sort_keys=True,
    )
    return hashlib.sha256(settings.encode()).hexdigest()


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


def run_task(text, base_dir, method=None, iterations=None, time_budget_s=None, key=""):
    """Worker side of one task: build the scenario from its YAML, optimise it, render
    the three output files; returns ``{"files": {name: text}, "task_time_s"}`` or
    ``{"error": one line, "task_time_s"}``."""
    from drakerelax.io.outputs import result_files
    from drakerelax.scenario import dump_spec, parse_spec, scenario_from_yaml
    from drakerelax.search import optimize
    from drakerelax.search.placement import with_absolute_model

    started = time.perf_counter()
    try:
        scenario = scenario_from_yaml(text, base_dir)
        result = optimize(scenario, method, iterations=iterations, time_budget_s=time_budget_s)
        files = {
            "scenario.yaml": dump_spec(with_absolute_model(parse_spec(text), base_dir)),
            TASK_FILE: json.dumps({"key": key}) + "\n",
            **result_files(result),
        }
    except DrakeRelaxError as error:
        return {"error": one_line(error, 300), "task_time_s": time.perf_counter() - started}
    return {"files": files, "task_time_s": time.perf_counter() - started}


def finished_summary(folder, key=None):
    """The summary of a finished task in ``folder``, or None: its summary.json parses
    (strict JSON, size-limited) to an object and, when ``key`` is given, the folder's
    :data:`TASK_FILE` records that key (:func:`task_key`): a task whose scenario, method
    or settings changed runs again."""
    from drakerelax.io.read_result import MAX_JSON_BYTES, _read_bytes, parse_json

    folder = Path(folder)
    if not (folder / "summary.json").is_file():
        return None
    try:
        recover(folder)  # a set whose commit was interrupted is completed first
        if key is not None:
            recorded = parse_json(_read_bytes(folder / TASK_FILE, 4096), folder / TASK_FILE)
            if not isinstance(recorded, dict) or recorded.get("key") != key:
                return None
        data = parse_json(_read_bytes(folder / "summary.json", MAX_JSON_BYTES), folder)
    except (OSError, DrakeRelaxError):
        return None
    return data if isinstance(data, dict) and "cost" in data else None


def _number(value):
    """A summary's number for the table: NaN for anything that is no finite number."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return math.nan
    return float(value) if math.isfinite(value) else math.nan


def _text(value, limit=100):
    return one_line(value, limit) if isinstance(value, str) else ""


def row_of(task, status, data=None, error="", task_time_s=math.nan):
    data = data or {}
    return {
        "task": task.name,
        "source": task.source,
        "parameter": task.parameter,
        "value": task.value,
        "status": status,
        # Any finished folder may be read here (edited, or written by another version):
        # every value is coerced to what the table shows.
        "cost": _number(data.get("cost")),
        "initial_cost": _number(data.get("initial_cost")),
        "units": _text(data.get("units")),
        "feasible": data.get("feasible") if isinstance(data.get("feasible"), bool) else "",
        "duration_s": _number(data.get("duration_s")),
        "min_duration_s": _number(data.get("min_duration_s")),
        "envelope_margin": _number(data.get("envelope_margin")),
        "evaluations": e if isinstance(e := data.get("evaluations"), int) else "",
        "wall_time_s": _number(data.get("wall_time_s")),
        "task_time_s": task_time_s,
        "error": error,
    }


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
    task_time_budget_s=None,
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
    task_time_budget_s : float, optional
        Each task's time limit (s): its search stops at that budget with the best path
        so far, and a task still running at twice the budget plus a minute is recorded as
        an error and cancelled (its worker restarted when the cluster is this batch's).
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
    if task_time_budget_s is not None and not (
        math.isfinite(task_time_budget_s) and task_time_budget_s > 0
    ):
        raise DrakeRelaxError(
            f"--task-time-budget: must be a positive number of seconds, got {task_time_budget_s}"
        )
    if task_time_budget_s is not None:
        time_budget_s = min(time_budget_s or math.inf, task_time_budget_s)
    tasks = tasks_of(scenarios)
    rows = {}
    pending = []
    for task in tasks:
        if task.error:
            rows[task.name] = row_of(task, "error", error=task.error)
            continue
        key = task_key(task, method, iterations, time_budget_s, task_time_budget_s)
        data = finished_summary(out / task.name, key)
        if data is not None:
            rows[task.name] = row_of(task, "skipped", data)
        else:
            pending.append((task, key))
    result = BatchResult(out, [], workers=0)
    cluster = None
    try:
        if pending:
            from drakerelax.batch.running import Cluster, run_pending

            cluster = Cluster(client, scheduler, workers, dashboard)
            result.workers = cluster.workers
            settings = (method, iterations, time_budget_s)
            run_pending(cluster, pending, out, rows, settings, task_time_budget_s, progress)
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        if cluster is not None:
            cluster.close()
        for task in tasks:
            rows.setdefault(task.name, row_of(task, "not run"))
        result.rows = [rows[task.name] for task in tasks]
        result.wall_time_s = time.perf_counter() - started
        write_summaries(result)
    return result
