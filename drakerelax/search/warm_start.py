"""Warm starts: continue a search from a saved (or in-memory) result.

A result records its volume parameters, the IK solution at each via-point and its motion
law's nodes (``parameters.json``, :func:`drakerelax.io.outputs.parameters`). To continue
it under a scenario of the same shape -- as many volumes, each with as many parameters
-- the parameters are projected into the scenario's volumes (a halved tolerance clips
them), each via-point's IK is warm-started from the saved configuration (so the path
keeps its IK branch), and a saved ``nodes`` law is replayed at the scenario's duration
when the scenario optimises its law (case B, case C).
"""

import json
import types
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.motion import Nodes, nodes_from

#: The file of a result folder that a warm start reads.
PARAMETERS_FILE = "parameters.json"


@dataclass
class StartPoint:
    """What a warm start needs of a previous result."""

    u: list  #: the parameters of each volume
    q: Optional[np.ndarray]  #: (n, nq) IK solutions at the via-points (warm starts)
    law_values: Optional[np.ndarray]  #: node values of a ``nodes`` law, else None
    source: str  #: where it came from (for the notes)
    cost: float = float("nan")  #: its cost under its own scenario


def start_point(source):
    """The :class:`StartPoint` of a :class:`~drakerelax.search.results.Result`, of a result
    folder (its ``parameters.json``), or of a StartPoint (returned as it is)."""
    if isinstance(source, StartPoint):
        return source
    if isinstance(source, (str, Path)):
        return _from_folder(Path(source))
    via_points = getattr(source, "via_points", None)
    if via_points is None:
        raise DrakeRelaxError(
            f"start: expected a Result or a result folder, got {type(source).__name__}"
        )
    law = getattr(source, "motion_law", None)
    return StartPoint(
        u=[np.array(p.u, float) for p in via_points],
        q=np.array([p.q for p in via_points], float),
        law_values=np.array(law.values, float) if isinstance(law, Nodes) else None,
        source=f"the result of {source.scenario.name}",
        cost=float(source.cost),
    )


def _from_folder(folder):
    if not folder.exists():
        raise DrakeRelaxError(f"start: {folder}: no such result folder")
    path = folder / PARAMETERS_FILE if folder.is_dir() else folder
    if not path.is_file():
        raise DrakeRelaxError(
            f"start: {path} not found (saved results hold it since warm starts exist; "
            "save the result again to continue it)"
        )
    try:
        data = json.loads(path.read_text())
        volumes = data["volumes"]
        u = [np.array(v["u"], float) for v in volumes]
        q = np.array([v["q"] for v in volumes], float) if all("q" in v for v in volumes) else None
        law = data.get("motion_law") or {}
        values = law.get("values")
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise DrakeRelaxError(f"start: {path}: not a parameters file ({error})") from None
    return StartPoint(
        u=u,
        q=q,
        law_values=None if values is None else np.array(values, float),
        source=str(folder),
        cost=float(data.get("cost", float("nan"))),
    )


def projected(point, volumes):
    """The start's parameters projected into ``volumes``; ScenarioError when the shapes
    differ (another number of volumes, or of parameters in one)."""
    if len(point.u) != len(volumes):
        raise ScenarioError(
            f"start: {point.source} has {len(point.u)} via-volumes, the scenario "
            f"{len(volumes)}: a warm start needs a scenario of the same shape"
        )
    out = []
    for index, (u, volume) in enumerate(zip(point.u, volumes)):
        if u.size != volume.num_parameters:
            raise ScenarioError(
                f"start: path[{index}] has {u.size} parameters in {point.source}, "
                f"{volume.num_parameters} in the scenario ({volume.kind})"
            )
        out.append(volume.project(u))
    return out


def start_law(point, law_nodes, duration):
    """The motion law a warm start replays: its saved nodes at ``duration``, resampled to
    ``law_nodes`` values when that differs; None to keep the scenario's law."""
    if point.law_values is None or not law_nodes:
        return None
    law = Nodes(duration, point.law_values)
    return law if law.values.size == law_nodes else nodes_from(law, law_nodes)


def evaluate_start(evaluator, point, law=None):
    """The evaluation of a warm start under ``evaluator``'s scenario: the projected
    parameters, each via-point's IK warm-started from the saved configuration (then, if
    that fails, chained from ``q_seed`` as the nominal path is).

    Raises
    ------
    IKError
        When the projected path cannot be reached either way.
    """
    if law is not None:
        evaluator.motion_law = law
    u = projected(point, evaluator.volumes)
    if point.q is not None and point.q.shape == (len(u), evaluator.robot.num_positions):
        # Every parameter differs from nan: each via-point is solved from its saved q.
        saved = types.SimpleNamespace(u=[np.full(x.size, np.nan) for x in u], q=point.q)
        try:
            return evaluator.evaluate(u, base=saved)
        except DrakeRelaxError:
            pass
    return evaluator.evaluate(u)
