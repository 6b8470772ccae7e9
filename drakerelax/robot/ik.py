"""Via-point inverse kinematics (paper §4.1: IK at via-points only): the closed form of
:class:`~drakerelax.robot.OrthoParallelIK` when the arm qualifies, else Drake's
``InverseKinematics`` (``Robot.ik`` chooses: "auto", "analytic" or "drake").

The closed form takes the branch within the joint limits nearest the warm start (in
joint distance scaled by the velocity limits), so it stays on the warm start's branch.

Drake first tries a program built once per robot: the joint limits and the target pin
below, re-targeted for each pose, solved by NLopt's SLSQP (~4x faster than building and
solving with SNOPT; NLopt fails on the volumes' one-sided constraints with infinite
bounds, and the pin alone implies membership). When that fails, the full program: the
volume's own constraints go in hard; the target pose ``pose(u)`` goes in as a tight
constraint. Orientation equalities in Drake (orientation, angle-between-vectors, gaze)
are bounds on a cosine, whose gradient vanishes exactly at an equality, and SNOPT then
stops up to 1e-3 rad away. So the target pose is pinned instead by three points of the
tool frame measured in the target frame T: the origin (all three coordinates), the tip
of z (its x and y) and the tip of x (its y). These six conditions fix the pose, are
independent, and have well-conditioned gradients.

Every solution is re-checked by forward kinematics against the volume; a failure is an
:class:`~drakerelax.errors.IKError` naming the via-point and the reason.
"""

import math
import weakref

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import IpoptSolver, NloptSolver, SnoptSolver, SolverOptions

from drakerelax.errors import IKError

#: Pinning tolerance of the target pose (m), well inside the membership tolerance.
PIN_TOL_M = 1e-7
#: Lever arm of the orientation points (m): 1e-6 m there is 2e-6 rad.
_LEVER_M = 0.5
#: Orientation bound of the rough first stage of a retried solve (rad).
_ROUGH_ANGLE_RAD = 0.05


def _approach(robot, X_WT, q_initial, index, fixed=None):
    """A configuration near the target pose, reached in steps of at most 60° along the
    geodesic from the warm start's orientation, or None.

    The point pin stalls when the warm start's orientation is far (≳ 90°) from the
    target's, and an orientation bound stalls near 180°, where its gradient vanishes:
    intermediate orientations avoid both. The volume's constraints are left out of
    these rough steps (the intermediate poses need not lie in it)."""
    R_start = robot.tool_pose(q_initial).rotation()
    angle = R_start.inverse().multiply(X_WT.rotation()).ToAngleAxis().angle()
    count = max(1, math.ceil(angle / (math.pi / 3)))
    start, end = R_start.ToQuaternion(), X_WT.rotation().ToQuaternion()
    q = q_initial
    for k in range(1, count + 1):
        R_k = RotationMatrix(start.slerp(k / count, end))
        result, q, _ = _solve(
            robot, None, RigidTransform(R_k, X_WT.translation()), q, index, False, fixed
        )
        if not result.is_success():
            return None
    return q


def _solve(robot, volume, X_WT, q_initial, index, pin, fixed=None):
    """One SNOPT solve; ``pin`` pins the target pose exactly, else only roughly.
    ``volume`` None leaves the volume's constraints out; ``fixed`` = (joint index,
    value) holds a redundant joint there."""
    global _SOLVER
    if _SOLVER is None:
        _SOLVER = _solver()
    plant = robot.plant
    frame_G, frame_W = robot.tool_frame, plant.world_frame()
    ik = InverseKinematics(plant, with_joint_limits=True)
    if volume is not None:
        volume.add_constraints(ik, frame_G, frame_W)
    if pin:
        _add_pin(ik, frame_G, frame_W, X_WT)
    else:
        tol = PIN_TOL_M
        ik.AddPositionConstraint(
            frame_G, np.zeros(3), frame_W, X_WT, np.full(3, -tol), np.full(3, tol)
        )
        ik.AddOrientationConstraint(
            frame_W, X_WT.rotation(), frame_G, RotationMatrix(), _ROUGH_ANGLE_RAD
        )
    prog = ik.get_mutable_prog()
    if fixed is not None:
        prog.AddBoundingBoxConstraint(fixed[1], fixed[1], ik.q()[fixed[0]])
    try:
        result = _SOLVER.Solve(prog, q_initial, None)
    except RuntimeError as error:  # Drake reports numerical trouble by raising
        raise IKError(index, f"solver error: {str(error).splitlines()[0]}") from None
    return result, np.asarray(result.GetSolution(ik.q()), float), prog


def _add_pin(ik, frame_G, frame_W, X_WT):
    """Pin G to X_WT by three of its points measured in T; returns the bindings."""
    tol, lever = PIN_TOL_M, _LEVER_M
    return [
        ik.AddPositionConstraint(
            frame_G, np.zeros(3), frame_W, X_WT, np.full(3, -tol), np.full(3, tol)
        ),
        ik.AddPositionConstraint(
            frame_G,
            np.array([0.0, 0.0, lever]),
            frame_W,
            X_WT,
            np.array([-tol, -tol, 0.0]),
            np.array([tol, tol, 2 * lever]),
        ),
        ik.AddPositionConstraint(
            frame_G,
            np.array([lever, 0.0, 0.0]),
            frame_W,
            X_WT,
            np.array([0.0, -tol, -lever]),
            np.array([2 * lever, tol, lever]),
        ),
    ]


class _PinnedProgram:
    """The joint limits and the target pin, built once per robot (and held joint) and
    re-targeted: only the pin's three bindings are replaced for each pose, and the
    held joint's bounds."""

    def __init__(self, robot, joint=None):
        self.robot = weakref.proxy(robot)  # the cache is keyed by the robot
        self.ik = InverseKinematics(robot.plant, with_joint_limits=True)
        self.prog = self.ik.get_mutable_prog()
        self.pin = []
        self.hold = None
        if joint is not None:
            self.hold = self.prog.AddBoundingBoxConstraint(0.0, 0.0, self.ik.q()[joint])

    def solve(self, X_WT, q_initial, value=None):
        """The configuration found, or None when NLopt fails."""
        if self.hold is not None:
            self.hold.evaluator().set_bounds([value], [value])
        for binding in self.pin:
            self.prog.RemoveConstraint(binding)
        frame_W = self.robot.plant.world_frame()
        self.pin = _add_pin(self.ik, self.robot.tool_frame, frame_W, X_WT)
        try:
            result = _NLOPT.Solve(self.prog, q_initial, _NLOPT_OPTIONS)
        except RuntimeError:
            return None
        q = np.asarray(result.GetSolution(self.ik.q()), float)
        return q if result.is_success() and np.all(np.isfinite(q)) else None


def _pinned_solve(robot, volume, X_WT, q_initial, fixed=None):
    """The fast Drake path: a checked configuration, or None (then the full program)."""
    if not _NLOPT_OK:
        return None
    joint, value = fixed if fixed is not None else (None, None)
    programs = _PINNED.setdefault(robot, {})
    program = programs.get(joint)
    if program is None:
        program = programs[joint] = _PinnedProgram(robot, joint)
    q = program.solve(X_WT, q_initial, value)
    if q is None or _why_not(robot, volume, q, fixed):
        return None
    return q


def _why_not(robot, volume, q, fixed=None):
    """Why ``q`` is no answer for ``volume`` (the exact re-check), or ''."""
    if not robot.within_position_limits(q, tol=1e-9):
        return "solution outside the joint limits"
    if fixed is not None and abs(q[fixed[0]] - fixed[1]) > 1e-9:
        name = robot.joint_names[fixed[0]]
        return f"{name} left its value {fixed[1]:.6g} rad (redundancy)"
    why = volume.why_outside(robot.tool_pose(q))
    return f"IK solution leaves the via-volume: {why}" if why else ""


def _no_branch(analytic, X_WT, robot=None, fixed=None):
    """Why the closed form found no branch for the pose X_WT, in words."""
    where = f"pose at {np.round(X_WT.translation(), 4).tolist()}"
    if fixed is not None:
        name = robot.joint_names[fixed[0]]
        return f"{where}: no IK branch within the limits with {name} at {fixed[1]:.6g} rad"
    if np.isnan(analytic.solve_all(X_WT)).all():
        return f"{where} is out of the arm's reach on every IK branch"
    return f"every IK branch of the {where} puts a joint outside its limits"


_NLOPT = NloptSolver()
_NLOPT_OK = _NLOPT.available() and _NLOPT.enabled()
_NLOPT_OPTIONS = SolverOptions()
_NLOPT_OPTIONS.SetOption(_NLOPT.solver_id(), NloptSolver.AlgorithmName(), "LD_SLSQP")
#: The pinned programs of each robot, by held joint (dropped with the robot).
_PINNED = weakref.WeakKeyDictionary()


def _solver():
    snopt = SnoptSolver()
    return snopt if snopt.available() and snopt.enabled() else IpoptSolver()


_SOLVER = None


def solve_via_point(robot, volume, u, q_initial, index):
    """Joint configuration putting the tool at ``volume.pose(u)``.

    Parameters
    ----------
    robot : Robot
    volume : ViaVolume
    u : array-like
        The volume's parameters.
    q_initial : array-like, shape (nq,)
        Warm start: the neighbouring via-point's solution (``q_seed`` for the first),
        which keeps the IK on one branch.
    index : int
        The via-point's index, for error messages.

    Returns
    -------
    q : ndarray, shape (nq,)

    Raises
    ------
    IKError
        When no configuration within the joint limits puts the tool there.
    """
    q_initial = np.clip(np.asarray(q_initial, float), robot.position_lower, robot.position_upper)
    X_WT = volume.pose(u)
    # A redundant arm's via-point (volumes/redundant_joint.py): that joint is held at
    # its search coordinate's value, the others solved (closed form when they qualify).
    joint, fixed = getattr(volume, "joint_index", None), None
    if joint is not None:
        fixed = (joint, volume.joint_value(u))
        q_initial[joint] = fixed[1]
        analytic = robot.locked_ik(joint) if robot.ik != "drake" else None
    else:
        analytic = robot.analytic_ik if robot.ik != "drake" else None
    if analytic is not None:
        q = analytic.nearest(X_WT, q_initial)
        if q is None:
            raise IKError(index, _no_branch(analytic, X_WT, robot, fixed))
    else:
        q = _pinned_solve(robot, volume, X_WT, q_initial, fixed)
        if q is not None:
            return q
        q = _snopt_solve(robot, volume, X_WT, q_initial, index, fixed)
    why = _why_not(robot, volume, q, fixed)
    if why:
        raise IKError(index, why)
    return q


def _snopt_solve(robot, volume, X_WT, q_initial, index, fixed=None):
    """The full program (volume constraints, pin; an approach in steps on failure)."""
    result, q, prog = _solve(robot, volume, X_WT, q_initial, index, True, fixed)
    if not result.is_success():
        q_near = _approach(robot, X_WT, q_initial, index, fixed)
        if q_near is not None:
            result, q, prog = _solve(robot, volume, X_WT, q_near, index, True, fixed)
    if not result.is_success():
        names = result.GetInfeasibleConstraintNames(prog)
        detail = f" (violated: {', '.join(names[:3])})" if names else ""
        raise IKError(
            index,
            f"{result.get_solution_result().name} from the warm start"
            f"{detail}; pose at {np.round(X_WT.translation(), 4).tolist()}",
        )
    return q
