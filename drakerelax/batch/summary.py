"""The summary of a batch run: batch.csv (one row per task) and batch.html (the table and
a plot of the cost against the swept parameter, self-contained)."""

import base64
import csv
import html
import io
import math

from drakerelax.io import write_atomically

#: The columns of batch.csv.
COLUMNS = (
    "task",
    "source",
    "parameter",
    "value",
    "status",
    "cost",
    "initial_cost",
    "units",
    "feasible",
    "duration_s",
    "min_duration_s",
    "envelope_margin",
    "evaluations",
    "wall_time_s",
    "task_time_s",
    "error",
)


def batch_csv(rows):
    """The contents of batch.csv."""
    stream = io.StringIO()
    writer = csv.DictWriter(stream, fieldnames=list(COLUMNS), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: repr(v) if isinstance(v, float) else v for k, v in row.items()})
    return stream.getvalue()


def write_summaries(result):
    """Write batch.csv and batch.html of ``result`` into its folder."""
    write_atomically(result.out / "batch.csv", batch_csv(result.rows))
    write_atomically(result.out / "batch.html", batch_html(result))


def _plot_png(rows):
    """A PNG (bytes) of cost against the swept value (or per task), or None."""
    import matplotlib

    matplotlib.use("agg", force=False)
    from matplotlib.figure import Figure

    # Only rows with a finite cost: a finished folder may hold any summary.json.
    ok = [r for r in rows if r["status"] in ("done", "skipped") and _number(r["cost"])]
    if not ok:
        return None
    figure = Figure(figsize=(6.4, 3.6), layout="constrained")
    axes = figure.subplots()
    parameters = {r["parameter"] for r in ok}
    numeric = len(parameters) == 1 and "" not in parameters and all(_number(r["value"]) for r in ok)
    if numeric:
        points = sorted((float(r["value"]), float(r["cost"]), bool(r["feasible"])) for r in ok)
        x = [p[0] for p in points]
        axes.plot(x, [p[1] for p in points], "-", color="0.6")
        for feasible, marker in ((True, "o"), (False, "x")):
            chosen = [p for p in points if p[2] == feasible]
            axes.plot(
                [p[0] for p in chosen], [p[1] for p in chosen], marker, ls="none",
                label="feasible" if feasible else "not feasible",
            )  # fmt: skip
        axes.set_xlabel(parameters.pop())
        axes.legend()
    else:
        axes.bar(range(len(ok)), [float(r["cost"]) for r in ok])
        axes.set_xticks(range(len(ok)), [r["task"][:24] for r in ok], rotation=30, ha="right")
    units = str(ok[0]["units"])
    axes.set_ylabel(f"cost ({units})" if units else "cost")
    axes.set_yscale("log" if all(float(r["cost"]) > 0 for r in ok) else "linear")
    axes.grid(True, alpha=0.3)
    stream = io.BytesIO()
    import numpy as np

    with np.errstate(over="ignore"):  # a cost near the float limit on a log axis
        figure.savefig(stream, format="png", dpi=100)
    return stream.getvalue()


def _number(text):
    try:
        return math.isfinite(float(text))
    except (TypeError, ValueError):
        return False


def _cell(value):
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return html.escape(str(value))


def batch_html(result):
    """A self-contained page: the batch's table and its cost plot (PNG inline)."""
    png = _plot_png(result.rows)
    image = (
        f'<img alt="cost against the swept parameter" src="data:image/png;base64,'
        f'{base64.b64encode(png).decode()}">'
        if png
        else "<p>No finished task to plot.</p>"
    )
    shown = [c for c in COLUMNS if c != "source"]
    head = "".join(f"<th>{html.escape(c)}</th>" for c in shown)
    body = "\n".join(
        f'<tr class="{html.escape(r["status"]).replace(" ", "-")}">'
        + "".join(f"<td>{_cell(r[c])}</td>" for c in shown)
        + "</tr>"
        for r in result.rows
    )
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>drakerelax batch</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; }}
table {{ border-collapse: collapse; font-size: 0.85em; }}
td, th {{ border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: left; }}
tr.error td {{ background: #fdd; }} tr.not-run td {{ color: #888; }}
</style></head><body>
<h1>drakerelax batch</h1>
<p>{html.escape(result.line())}</p>
{image}
<table><thead><tr>{head}</tr></thead><tbody>
{body}
</tbody></table>
</body></html>
"""
