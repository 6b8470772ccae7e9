"""Many runs: batch optimisations as Dask tasks (:mod:`~drakerelax.batch.tasks`), their
summary files (:mod:`~drakerelax.batch.summary`), and the paper's case study that
``drakerelax demo`` prints (:mod:`~drakerelax.batch.case_study`)."""

from drakerelax.batch.summary import COLUMNS, batch_csv, batch_html, write_summaries
from drakerelax.batch.tasks import BatchResult, Task, batch, finished_summary, run_task, tasks_of

__all__ = [
    "COLUMNS",
    "BatchResult",
    "Task",
    "batch",
    "batch_csv",
    "batch_html",
    "finished_summary",
    "run_task",
    "tasks_of",
    "write_summaries",
]
