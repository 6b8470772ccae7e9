"""Warm starts: continue a search from a saved (or in-memory) result.

A result records its volume parameters with their bounds, the IK solution at each
via-point and its motion law's nodes (``parameters.json``,
:func:`drakerelax.io.outputs.parameters`). To continue it under a scenario of the same
shape -- as many volumes, each with as many parameters -- the start is put into the
scenario's volumes in up to three ways, and the cheapest path is taken (a feasible one
first):

* *scaled*: each parameter scaled by the ratio of its new bound to its old one (a halved
  tolerance halves the deviations: the path keeps its shape);
* *clipped*: the parameters projected onto the new sets as they are;
* *poses kept*: for each volume that moved, the parameters whose pose is nearest the
  saved via-point's pose (by FK of its saved configuration), so a moved isocenter keeps
  the tool where it was and the joint path nearly unchanged.

Each via-point's IK is warm-started from the saved configuration (so the path keeps its
IK branch), and a saved ``nodes`` law is replayed at the scenario's duration when the
scenario optimises its law (case B, case C).
"""

import time
import types
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np
from scipy.optimize import least_squares

from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.io.read_result import MAX_JSON_BYTES, ResultFileError, _read_bytes, parse_json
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
    lower: Optional[list] = None  #: each volume's parameter bounds when it was saved
    upper: Optional[list] = None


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
    volumes = source.scenario.volumes
    return StartPoint(
        u=[np.array(p.u, float) for p in via_points],
        q=np.array([p.q for p in via_points], float),
        law_values=np.array(law.values, float) if isinstance(law, Nodes) else None,
        source=f"the result of {source.scenario.name}",
        cost=float(source.cost),
        lower=[np.array(v.lower, float) for v in volumes],
        upper=[np.array(v.upper, float) for v in volumes],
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
        # Strict JSON, its size bounded unread (a result folder is input:
        # drakerelax.io.read_result), every number finite (checked below).
        data = parse_json(_read_bytes(path, MAX_JSON_BYTES), path)
        volumes = data["volumes"]
        u = [np.array(v["u"], float) for v in volumes]
        q = np.array([v["q"] for v in volumes], float) if all("q" in v for v in volumes) else None
        law = data.get("motion_law") or {}
        values = law.get("values")
        bounded = all("lower" in v and "upper" in v for v in volumes)
        lower = [np.array(v["lower"], float) for v in volumes] if bounded else None
        upper = [np.array(v["upper"], float) for v in volumes] if bounded else None
        arrays = u + ([q] if q is not None else []) + (lower or []) + (upper or [])
        if values is not None:
            arrays.append(np.array(values, float))
        if not all(np.all(np.isfinite(a)) for a in arrays):
            raise ValueError("a value is not a finite number")
    except ResultFileError as error:
        raise DrakeRelaxError(f"start: {error}") from None
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
        raise DrakeRelaxError(f"start: {path}: not a parameters file ({error})") from None
    return StartPoint(
        u=u,
        q=q,
        law_values=None if values is None else np.array(values, float),
        source=str(folder),
        cost=float(data.get("cost", float("nan"))),
        lower=lower,
        upper=upper,
    )


def projected(point, volumes):
    """The start's parameters projected into ``volumes`` as they are (*clipped*);
    ScenarioError when the shapes differ (another number of volumes, or of parameters
    in one)."""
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


def scaled(point, volumes):
    """The start's parameters scaled by each bound's ratio new / old (the side of the
    parameter's sign), then projected; None without the saved bounds."""
    if point.lower is None or len(point.lower) != len(volumes):
        return None
    out = []
    for u, lo, hi, volume in zip(point.u, point.lower, point.upper, volumes):
        if lo.size != u.size:
            return None
        ratio = np.where(u >= 0, _ratio(volume.upper, hi), _ratio(volume.lower, lo))
        out.append(volume.project(u * ratio))
    return out


def _ratio(new, old):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.abs(old) > 0, new / old, 1.0)


def poses_kept(point, volumes, robot, u):
    """``u`` with the parameters of each volume whose pose at ``u`` differs from the saved
    via-point's pose (FK of its saved configuration) moved to the pose nearest it
    (position, and approach axis weighted by the distance to the volume's nominal
    point); None without saved configurations or when no volume moved."""
    if point.q is None or point.q.shape != (len(volumes), robot.num_positions):
        return None
    out, moved = [], False
    for volume, u_i, q_i in zip(volumes, u, point.q):
        X_old = robot.tool_pose(q_i)
        p_old, z_old = X_old.translation(), X_old.rotation().matrix()[:, 2]
        scale = max(float(np.linalg.norm(volume.nominal_pose.translation() - p_old)), 0.1)

        def residual(x, volume=volume, p_old=p_old, z_old=z_old, scale=scale):
            X = volume.pose(x)
            return np.concatenate(
                [X.translation() - p_old, scale * (X.rotation().matrix()[:, 2] - z_old)]
            )

        if u_i.size == 0 or np.max(np.abs(residual(u_i))) < 1e-9:
            out.append(u_i)
            continue
        free = volume.upper > volume.lower
        if not np.any(free):
            out.append(u_i)
            continue
        x0 = np.clip(u_i[free], volume.lower[free], volume.upper[free])

        def on_free(x, u_i=u_i, free=free, residual=residual):
            full = u_i.copy()
            full[free] = x
            return residual(full)

        fit = least_squares(on_free, x0, bounds=(volume.lower[free], volume.upper[free]))
        full = u_i.copy()
        full[free] = fit.x
        out.append(volume.project(full))
        moved = True
    return out if moved else None


def start_law(point, law_nodes, duration):
    """The motion law a warm start replays: its saved nodes at ``duration``, resampled to
    ``law_nodes`` values when that differs; None to keep the scenario's law."""
    if point.law_values is None or not law_nodes:
        return None
    law = Nodes(duration, point.law_values)
    return law if law.values.size == law_nodes else nodes_from(law, law_nodes)


def evaluate_start(evaluator, point, law=None, candidates=False, deadline=None):
    """The evaluation of a warm start under ``evaluator``'s scenario: the projected
    parameters -- with ``candidates``, also the scaled ones and those that keep the
    saved poses, the cheapest path taken (a feasible one first) -- each via-point's IK
    warm-started from the saved configuration (then, if that fails, chained from
    ``q_seed`` as the nominal path is). With ``candidates``, returns ``(evaluation,
    how)``, ``how`` naming the way taken; before a ``deadline`` (``time.perf_counter()``)
    a further way is tried only while there is time for it (the clipped start's time
    twice, four times for the poses, whose fit costs more).

    Raises
    ------
    IKError
        When the start cannot be reached in any way.
    """
    if law is not None:
        evaluator.motion_law = law
    clipped = projected(point, evaluator.volumes)
    if not candidates:
        return _evaluate(evaluator, point, clipped)
    found, error = [], None
    clock = time.perf_counter()
    try:
        found.append((_evaluate(evaluator, point, clipped), "clipped"))
    except DrakeRelaxError as failed:
        error = failed
    took = time.perf_counter() - clock
    ways = (
        ("scaled", 2.0, lambda: scaled(point, evaluator.volumes)),
        ("poses kept", 4.0, lambda: poses_kept(point, evaluator.volumes, evaluator.robot, clipped)),
    )
    for how, cost, make in ways:
        if deadline is not None and time.perf_counter() + cost * took > deadline:
            continue
        u = make()
        if u is None or all(np.array_equal(a, b) for a, b in zip(u, clipped)):
            continue
        try:
            found.append((_evaluate(evaluator, point, u), how))
        except DrakeRelaxError as failed:
            error = failed
    if not found:
        raise error
    return min(found, key=lambda pair: (not pair[0].feasibility.ok, pair[0].cost))


def _evaluate(evaluator, point, u):
    if point.q is not None and point.q.shape == (len(u), evaluator.robot.num_positions):
        # Every parameter differs from nan: each via-point is solved from its saved q.
        saved = types.SimpleNamespace(u=[np.full(x.size, np.nan) for x in u], q=point.q)
        try:
            return evaluator.evaluate(u, base=saved)
        except DrakeRelaxError:
            pass
    return evaluator.evaluate(u)
