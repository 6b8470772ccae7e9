"""The report's plots: matplotlib figures (no pyplot state), embedded as PNG data URIs.

Cost after each iteration (the paper's Fig. 6), the motion law and its speed profile
(Fig. 5), joint jerk before and after, joint velocity and acceleration as fractions of
their limits; and, for notebooks, the speed envelope's phase plane and a program's
limits.
"""

import base64
import io
import math

import numpy as np

from drakerelax.report.source import scenario_of


def plot_images(result, scenario):
    """The report's plots as ``(key, caption, base64 PNG)`` triples."""
    return [(key, caption, _png(figure)) for key, caption, figure in _plots(result, scenario)]


def figures(result, scenario=None):
    """The report's plots as matplotlib figures, by key ("cost", "motion-law", "jerk",
    "limits"), e.g. to show them in a notebook."""
    return {key: figure for key, _, figure in _plots(result, scenario_of(result, scenario))}


def _plots(result, scenario):
    samples = result.trajectory.sample(result.sample_rate_hz)
    initial = (
        result.initial_trajectory.sample(result.sample_rate_hz)
        if result.initial_trajectory is not None
        else None
    )
    return [
        (
            "cost",
            "Cost after each iteration of the search (cf. the paper's Fig. 6)"
            + (
                "; right: the motion-law search on the initial path (case B)"
                if result.motion_law_history
                else ""
            ),
            _cost_figure(result),
        ),
        (
            "motion-law",
            "Motion law: normalised arc length s(t) and velocity profile ṡ(t) "
            "(cf. the paper's Fig. 5)"
            + ("; before and after its optimisation" if _law_changed(result) else ""),
            _motion_law_figure(result),
        ),
        (
            "jerk",
            "Joint jerk over time, initial and optimised trajectory",
            _jerk_figure(result, samples, initial),
        ),
        (
            "limits",
            "Joint velocity and acceleration as a fraction of their limits",
            _limits_figure(result, scenario, samples, initial),
        ),
    ] + (
        [
            (
                "clearance",
                "Clearance over time (the pair nearest its margin at each sample), "
                "against each pair's margin",
                _clearance_figure(result, scenario),
            )
        ]
        if getattr(result, "clearance", None) is not None
        else []
    )


def _figure(width, height):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def _png(figure):
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=100)
    return base64.b64encode(buffer.getvalue()).decode("ascii")


def _law_changed(result):
    return (
        result.initial_motion_law is not None
        and result.motion_law is not None
        and result.initial_motion_law is not result.motion_law
    )


#: What one iteration of each search method is, for the convergence plot's axis.
ITERATION_NAMES = {"rubber_band": "sweep", "minimax": "SLP iteration", "global": "local run"}


def _cost_figure(result):
    figure = _figure(10, 3.6)
    axes = figure.subplots(1, 2 if result.motion_law_history else 1, squeeze=False)[0]
    # An infeasible start's restoration phase first (grey), then the best feasible cost.
    restoring = [entry["cost"] for entry in result.restoration_history]
    if restoring:
        axes[0].plot(np.arange(len(restoring)), restoring, "o-", color="tab:gray", markersize=3)
    sweeps = len(restoring) + np.arange(len(result.history))
    axes[0].plot(sweeps, result.history, "o-", color="tab:green", markersize=3)
    shown = list(result.history) + restoring
    axes[0].set(
        xlabel=ITERATION_NAMES.get(result.method, "iteration"),
        ylabel=f"{result.cost_name} ({result.units})",
        title=f"{result.method}: {result.initial_cost:.4g} → {result.cost:.4g}",
    )
    if min(shown) > 0 and max(shown) / min(shown) > 20:
        axes[0].set_yscale("log")  # minimax: two orders of magnitude
    else:
        axes[0].set_ylim(0, 1.08 * max(shown))
    axes[0].grid(alpha=0.3)
    if result.motion_law_history:
        history = result.motion_law_history
        axes[1].plot(np.arange(len(history)), history, "o-", color="tab:purple", markersize=3)
        axes[1].set(
            xlabel="sweep",
            ylabel=f"{result.cost_name} ({result.units})",
            title=f"motion-law search: {history[0]:.4g} → {history[-1]:.4g}",
        )
        axes[1].set_ylim(0, 1.08 * max(history))
        axes[1].grid(alpha=0.3)
    return figure


def _clearance_figure(result, scenario):
    """The distance of the pair nearest its margin (Drake's scene graph, every sample)
    over time, against each pair's margin: the obstacles' when there are obstacles, the
    robot's against itself when self-collision is checked."""
    figure = _figure(10, 3.2)
    axes = figure.subplots()
    for clearance, label, style in (
        (result.initial_clearance, "initial", ":"),
        (result.clearance, "optimised", "-"),
    ):
        if clearance is not None:
            axes.plot(clearance.t, 1e3 * clearance.distance, style, label=label)
    c = result.clearance
    margins = {}
    if scenario.robot.obstacles:
        margins["margin to the obstacles"] = c.min_distance
    if c.self_margin is not None:
        margins["margin to itself"] = c.self_margin
    for (label, value), style in zip(margins.items(), ("-", "--")):
        axes.axhline(1e3 * value, color="tab:red", lw=1, ls=style, label=label)
    axes.axhline(0.0, color="black", lw=0.5)
    against = "the robot against itself" if c.is_self_pair else "to an obstacle"
    axes.set(
        xlabel="t (s)",
        ylabel="clearance (mm)",
        title=f"closest to its margin: {1e3 * c.min_clearance_m:.1f} mm ({against})\n"
        f"{c.pair[0]} – {c.pair[1]} at {c.time_s:.2f} s",
    )
    axes.title.set_fontsize(10)
    figure.legend(loc="outside right upper", fontsize=8, frameon=False)
    axes.grid(alpha=0.3)
    return figure


def _motion_law_figure(result):
    figure = _figure(10, 3.6)
    ax_s, ax_v = figure.subplots(1, 2)
    t = np.linspace(0.0, result.duration_s, 801)
    laws = [
        ("optimised law" if _law_changed(result) else "law", result.motion_law, "tab:blue", "-")
    ]
    if _law_changed(result):
        laws.insert(0, ("initial law", result.initial_motion_law, "tab:gray", "--"))
    for label, law, colour, style in laws:
        s, sd = law.evaluate(t)[:2]
        ax_s.plot(t, s, style, color=colour, label=f"{label}: {law.describe()}")
        ax_v.plot(t, sd, style, color=colour, label=label)
        values = getattr(law, "values", None)
        if values is not None:
            ax_s.plot(law.times, values, "o", color=colour, markersize=3)
    ax_s.set(xlabel="t (s)", ylabel="s (normalised arc length)", title="s(t)")
    ax_v.set(xlabel="t (s)", ylabel="ṡ (1/s)", title="velocity profile ṡ(t)")
    length = getattr(result.trajectory, "path_length", None)
    if length:
        ax_v.secondary_yaxis(
            "right", functions=(lambda x: x * length, lambda y: y / length)
        ).set_ylabel(f"tool speed (m/s), path {length:.3f} m")
    for axes in (ax_s, ax_v):
        axes.grid(alpha=0.3)
    ax_s.legend(fontsize=8, loc="upper left")
    return figure


def _jerk_figure(result, samples, initial):
    n = samples.q.shape[1]
    columns = min(3, n)
    rows = math.ceil(n / columns)
    figure = _figure(10, 2.3 * rows + 0.6)
    axes = np.atleast_1d(figure.subplots(rows, columns, sharex=True, squeeze=False)).ravel()
    for j in range(n):
        ax = axes[j]
        if initial is not None:
            ax.plot(initial.t, initial.qddd[:, j], color="tab:gray", lw=0.9, label="initial")
        ax.plot(samples.t, samples.qddd[:, j], color="tab:red", lw=0.9, label="optimised")
        ax.set_title(samples.joint_names[j], fontsize=9)
        ax.grid(alpha=0.3)
        if j % columns == 0:
            ax.set_ylabel("jerk (rad/s³)")
        if j >= n - columns:
            ax.set_xlabel("t (s)")
    for ax in axes[n:]:
        ax.set_visible(False)
    axes[0].legend(fontsize=8)
    before = np.max(np.abs(initial.qddd)) if initial is not None else math.nan
    after = np.max(np.abs(samples.qddd))
    figure.suptitle(f"max |q⃛|: initial {before:.4g} → optimised {after:.4g} rad/s³")
    return figure


def _limits_figure(result, scenario, samples, initial):
    """|q̇| and |q̈| as fractions of their limits; a panel whose joints have no limit says
    so in one line instead of an empty frame. The joints' legend sits above the panels
    and the limit's label right of them, so neither covers the other or a curve."""
    robot = scenario.robot
    nq = samples.q.shape[1]
    figure = _figure(10, 6.4)
    axes = figure.subplots(2, 1, sharex=True)
    colours = [f"C{j}" for j in range(nq)]
    drawn = {}
    for ax, kind, attribute, limits in (
        (axes[0], "velocity", "qd", robot.velocity_limits),
        (axes[1], "acceleration", "qdd", robot.acceleration_limits),
    ):
        limits = np.full(nq, np.inf) if limits is None else np.asarray(limits, float)
        known = np.isfinite(limits) & (limits > 0)
        if not known.any():
            ax.set_axis_off()
            ax.text(
                0.5, 0.5,
                f"{kind}: nothing to plot, no joint has a limit on it (neither the model "
                f"nor the scenario's robot.{kind}_limits gives one)",
                ha="center", va="center", fontsize=10, transform=ax.transAxes, wrap=True,
            )  # fmt: skip
            continue
        scale = np.where(known, limits, 1.0)
        worst = 0.0
        for j, name in enumerate(samples.joint_names):
            if not known[j]:
                continue
            ratio = np.abs(getattr(samples, attribute)[:, j]) / scale[j]
            worst = max(worst, float(ratio.max()))
            drawn[name] = ax.plot(samples.t, ratio, color=colours[j], lw=1.1)[0]
            if initial is not None:
                ax.plot(
                    initial.t,
                    np.abs(getattr(initial, attribute)[:, j]) / scale[j],
                    color=colours[j],
                    lw=0.7,
                    ls=":",
                    alpha=0.7,
                )
        ax.axhline(1.0, color="black", lw=1.2, ls="--")
        ax.annotate(
            "limit", xy=(1.0, 1.0), xycoords=("axes fraction", "data"), xytext=(4, 0),
            textcoords="offset points", va="center", ha="left", fontsize=8,
        )  # fmt: skip
        ax.set_ylabel(f"|{kind}| / limit")
        missing = [n for n, k in zip(samples.joint_names, known) if not k]
        title = f"{kind}: peak {100 * worst:.0f} % of its limit"
        if missing:
            title += f"\n(no {kind} limit for {_short_list(missing)})"
        ax.set_title(title, fontsize=10)
        ax.set_ylim(0.0, max(1.1, 1.05 * worst))
        ax.grid(alpha=0.3)
    from matplotlib.lines import Line2D

    handles = list(drawn.values()) + [
        Line2D([], [], color="gray", lw=1.1, label="optimised"),
        Line2D([], [], color="gray", lw=0.7, ls=":", label="initial"),
    ]
    labels = list(drawn) + ["optimised (solid)", "initial (dotted)"]
    # One row when the names fit the figure's width (≈ 110 characters at this size), else two.
    wide = sum(len(label) + 6 for label in labels) > 110
    columns = math.ceil(len(labels) / 2) if wide else len(labels)
    figure.legend(handles, labels, loc="outside upper center", ncol=columns, fontsize=8,
                  frameon=False)  # fmt: skip
    shown = axes[1] if axes[1].axison else axes[0]
    shown.tick_params(labelbottom=True)
    shown.set_xlabel("t (s)")
    return figure


def _short_list(names, at_most=4):
    """``a, b, c`` or ``a, b, c and 3 more``: a list that fits a title."""
    shown = ", ".join(names[:at_most])
    return shown if len(names) <= at_most else f"{shown} and {len(names) - at_most} more"


# --- feasibility plots (notebooks) ---------------------------------------------------------
def phase_plane_figure(envelope, motion_laws):
    """The phase plane of a path: toppra's maximal path velocity ṡ*(σ) and the path
    velocity ṡ(σ) of each motion law in ``motion_laws`` (a dict label → law).

    Parameters
    ----------
    envelope : drakerelax.envelope.SpeedEnvelope
    """
    figure = _figure(9, 4)
    axes = figure.subplots()
    sigma = envelope.gridpoints
    axes.fill_between(
        sigma, envelope.sd_max, color="tab:green", alpha=0.15, label="admissible (below ṡ*)"
    )
    axes.plot(
        sigma,
        envelope.sd_max,
        color="tab:green",
        label=f"ṡ*(σ), time-optimal: {envelope.min_duration_s:.2f} s",
    )
    for label, law in motion_laws.items():
        t = law.time_at(sigma)
        axes.plot(sigma, law.evaluate(t)[1], label=f"{label} (T = {law.duration:g} s)")
    axes.set(
        xlabel="normalised arc length σ",
        ylabel="path velocity ṡ (1/s)",
        title="phase plane of the path",
    )
    axes.set_ylim(0, 1.1 * max(float(np.max(envelope.sd_max)), 1e-9))
    axes.grid(alpha=0.3)
    axes.legend(loc="upper right", fontsize=8)
    return figure


def program_figure(samples, velocity_limits, acceleration_limits):
    """Joint positions and |q̇|, |q̈| against the limits of a sampled robot program
    (:class:`drakerelax.approach.ProgramSamples`), its segments shaded."""
    figure = _figure(10, 7)
    axes = figure.subplots(3, 1, sharex=True)
    t = samples.t
    names = np.asarray(samples.segment)
    shades = {"approach": "tab:blue", "retract": "tab:orange"}
    for ax in axes:
        for name, colour in shades.items():
            inside = names == name
            if np.any(inside):
                ax.axvspan(t[inside][0], t[inside][-1], color=colour, alpha=0.08)
        ax.grid(alpha=0.3)
    for j, joint in enumerate(samples.joint_names):
        axes[0].plot(t, samples.q[:, j], label=joint)
        axes[1].plot(t, np.abs(samples.qd[:, j]) / velocity_limits[j])
        axes[2].plot(t, np.abs(samples.qdd[:, j]) / acceleration_limits[j])
    for ax in axes[1:]:
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle="--")
    axes[0].set(ylabel="q (rad)", title="approach (blue) · motion · retract (orange)")
    axes[0].legend(fontsize=7, ncol=6, loc="upper right")
    axes[1].set(ylabel="|q̇| / limit")
    axes[2].set(ylabel="|q̈| / limit", xlabel="t (s)")
    return figure
