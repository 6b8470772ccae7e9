"""Median µs per via-point IK solve: the closed form, Drake InverseKinematics with SNOPT
(the program rebuilt for every solve, as before issue 11) and the kept Drake path (one
program per robot, re-targeted, NLopt SLSQP; SNOPT only when it fails), in one run.

Targets: the case-A C-arm arc (21 cones, nominal and perturbed parameters, warm-started
from the chained nominal solution, as the evaluator does), and a UR5e weld seam of 12
pose balls (notebooks/02_custom_robot.ipynb), where the closed form is the offset-wrist
one (robot/ur_ik.py).

Run from the checkout: ``.venv/bin/python benchmarks/bench_ik.py``
"""

import time

import numpy as np
from pydrake.math import RollPitchYaw

import drakerelax as dr
import drakerelax.robot.ik as ik_module


def median_us(solve, cases, repeats):
    times = []
    for _ in range(repeats):
        for case in cases:
            start = time.perf_counter()
            solve(*case)
            times.append(time.perf_counter() - start)
    return 1e6 * float(np.median(times))


def snopt_solve(robot, volume, u, q_warm, index):
    """Drake IK as before: the full program built and solved with SNOPT."""
    q_warm = np.clip(q_warm, robot.position_lower, robot.position_upper)
    return ik_module._snopt_solve(robot, volume, volume.pose(u), q_warm, index)


def cases(robot, volumes, q_seed, per_volume, seed):
    """(volume, u, warm start, index): nominal and perturbed parameters of each volume."""
    rng, q, out = np.random.default_rng(seed), q_seed, []
    for index, volume in enumerate(volumes):
        q = dr.solve_via_point(robot, volume, volume.nominal_parameters, q, index)
        for k in range(per_volume):
            u = (
                volume.nominal_parameters
                if k == 0
                else 0.3 * rng.uniform(volume.lower, volume.upper)
            )
            out.append((volume, u, q, index))
    return out


def ur5e_seam(count=12, ik="auto"):
    robot = dr.Robot("package://drakerelax/robots/ur5e.urdf", "tool0", ik=ik)
    q_seed = np.array([0.0, -1.7, 1.9, -1.8, -1.57, 0.0])
    X = robot.tool_pose(q_seed)
    rpy_deg = np.degrees(RollPitchYaw(X.rotation()).vector())
    volumes = [
        dr.PoseBall(X.translation() + [0.0, s, 0.0], rpy_deg, 0.002, 10, 180)
        for s in np.linspace(0.0, 0.4, count)
    ]
    return robot, volumes, q_seed


def main():
    case_a = dr.load_scenario(dr.bundled_scenario("carm_case_a"))
    carm_drake = dr.Robot("package://drakerelax/robots/carm_robot.urdf", "xray_source", ik="drake")
    carm_cases = cases(case_a.robot, case_a.volumes, case_a.q_seed, 5, 0)
    solvers = {
        "closed form (OrthoParallelIK.nearest)": lambda v, u, q, i: dr.solve_via_point(
            case_a.robot, v, u, q, i
        ),
        "Drake, SNOPT, program per solve": lambda v, u, q, i: snopt_solve(carm_drake, v, u, q, i),
        "Drake, NLopt, program per robot": lambda v, u, q, i: dr.solve_via_point(
            carm_drake, v, u, q, i
        ),
    }
    print(f"C-arm case A: {len(carm_cases)} solves per repeat (21 cones x 5 targets)")
    carm = {name: median_us(lambda *c, s=s: s(*c), carm_cases, 5) for name, s in solvers.items()}
    for name, us in carm.items():
        print(f"  {name:40s} {us:9.1f} µs   SNOPT / this {carm[list(carm)[1]] / us:6.1f}x")

    robot, volumes, q_seed = ur5e_seam()
    drake, _, _ = ur5e_seam(ik="drake")
    ur_cases = cases(robot, volumes, q_seed, 10, 1)
    ur = {
        "Drake, SNOPT, program per solve": median_us(
            lambda v, u, q, i: snopt_solve(drake, v, u, q, i), ur_cases, 3
        ),
        "Drake, NLopt, program per robot": median_us(
            lambda v, u, q, i: dr.solve_via_point(drake, v, u, q, i), ur_cases, 3
        ),
        "closed form (OffsetWristIK.nearest)": median_us(
            lambda v, u, q, i: dr.solve_via_point(robot, v, u, q, i), ur_cases, 3
        ),
    }
    print(f"UR5e weld seam (12 pose balls): {len(ur_cases)} solves per repeat")
    for name, us in ur.items():
        print(f"  {name:40s} {us:9.1f} µs   SNOPT / this {ur[list(ur)[0]] / us:6.1f}x")


if __name__ == "__main__":
    main()
