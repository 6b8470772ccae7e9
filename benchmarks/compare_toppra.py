"""The two TOPP-RA implementations on the case-A paths: the ``toppra`` package and Drake's
``pydrake.multibody.optimization.Toppra`` (why ``drakerelax.check.envelope`` uses the former).

For the initial path and the path after one iteration, on uniform σ grids, each solver's
time-optimal law is sampled at 1 kHz and judged by the grid check: the largest ratio of
|q̇| to its limit and of |q̈| to its limit (1.0 = exactly touching; above = a violation of
that size). Also printed: the minimum duration and the wall time per call.

    .venv/bin/python benchmarks/compare_toppra.py
"""

import logging
import time

import numpy as np
from pydrake.multibody.optimization import Toppra, ToppraDiscretization
from pydrake.trajectories import PiecewisePolynomial

import drakerelax as dr
from drakerelax.check.envelope import speed_envelope
from drakerelax.evaluation.evaluator import Evaluator

logging.getLogger("drake").setLevel(logging.CRITICAL)
GRIDS = (200, 500, 1000, 2000)
RATE = 1000.0


def usage(trajectory, robot, sigma, sd, sdd):
    Q1, Q2 = trajectory.path(sigma, 1), trajectory.path(sigma, 2)
    qd = Q1 * sd[:, None]
    qdd = Q2 * sd[:, None] ** 2 + Q1 * sdd[:, None]
    return (
        np.max(np.abs(qd) / robot.velocity_limits),
        np.max(np.abs(qdd) / robot.acceleration_limits),
    )


def package(trajectory, robot, n):
    started = time.perf_counter()
    envelope = speed_envelope(
        trajectory.path, robot.velocity_limits, robot.acceleration_limits, gridpoints=n
    )
    seconds = time.perf_counter() - started
    t = np.arange(0.0, envelope.min_duration_s, 1.0 / RATE)
    return envelope.min_duration_s, seconds, usage(trajectory, robot, *envelope.time_optimal(t))


def drake(trajectory, robot, n, discretization):
    spline = trajectory._path  # the re-splined Q̃(σ); Hermite data reproduce it exactly
    started = time.perf_counter()
    path = PiecewisePolynomial.CubicHermite(spline.x, spline(spline.x).T, spline(spline.x, 1).T)
    toppra = Toppra(path, robot.plant, np.linspace(0.0, 1.0, n + 1))
    toppra.AddJointVelocityLimit(-robot.velocity_limits, robot.velocity_limits)
    toppra.AddJointAccelerationLimit(
        -robot.acceleration_limits, robot.acceleration_limits, discretization
    )
    s_of_t = toppra.SolvePathParameterization()
    seconds = time.perf_counter() - started
    if s_of_t is None:
        return None, seconds, (np.nan, np.nan)
    T = s_of_t.end_time()
    t = np.arange(0.0, T, 1.0 / RATE)
    values = [np.array([s_of_t.EvalDerivative(ti, k)[0, 0] for ti in t]) for k in (0, 1, 2)]
    return T, seconds, usage(trajectory, robot, np.clip(values[0], 0, 1), values[1], values[2])


def main():
    scenario = dr.load_scenario(dr.bundled_scenario("carm_case_a"))
    robot = scenario.robot
    evaluator = Evaluator.of(scenario)
    paths = {
        "initial": evaluator.initial().trajectory,
        "1 iteration": dr.optimize(scenario, "rubber_band", iterations=1).trajectory,
    }
    solvers = {
        "toppra package (seidel)": lambda tr, n: package(tr, robot, n),
        "Drake Toppra, interpolation": lambda tr, n: drake(
            tr, robot, n, ToppraDiscretization.kInterpolation
        ),
        "Drake Toppra, collocation": lambda tr, n: drake(
            tr, robot, n, ToppraDiscretization.kCollocation
        ),
    }
    print(
        f"{'path':12s} {'solver':28s} {'N':>5s} {'T_min s':>8s} {'ms':>7s} "
        f"{'max |qd|/lim':>12s} {'max |qdd|/lim':>13s}"
    )
    for name, trajectory in paths.items():
        for solver, solve in solvers.items():
            for n in GRIDS:
                T, seconds, (uv, ua) = solve(trajectory, n)
                T_text = f"{T:8.4f}" if T is not None else "  failed"
                print(
                    f"{name:12s} {solver:28s} {n:5d} {T_text} {1e3 * seconds:7.1f} "
                    f"{uv:12.4f} {ua:13.4f}"
                )


if __name__ == "__main__":
    main()
