"""The result of an optimisation: a finished record of the best path found, and its
via-points re-derived by forward kinematics."""

import math
from dataclasses import dataclass, field, replace
from typing import Optional

import numpy as np

from drakerelax.errors import StopReason
from drakerelax.io import outputs
from drakerelax.volumes.geometry import angle_between


@dataclass(frozen=True)
class ViaPoint:
    """A via-point of a result, re-derived by forward kinematics from its IK solution."""

    index: int
    time: float  #: s, when the trajectory passes it
    q: np.ndarray  #: joint configuration (rad, m)
    position: np.ndarray  #: p_WG, m
    quaternion_wxyz: np.ndarray  #: R_WG
    inside: bool  #: inside its volume, by FK
    deviation_m: float  #: distance from the volume's nominal position
    deviation_rad: float  #: angle of the approach axis from the nominal one
    u: Optional[np.ndarray] = field(default=None)  #: the volume's parameters

    def as_dict(self):
        return {
            "index": self.index,
            "time": float(self.time),
            "q": outputs.floats(self.q),
            "position": outputs.floats(self.position),
            "quaternion_wxyz": outputs.floats(self.quaternion_wxyz),
            "inside": bool(self.inside),
            "deviation_m": float(self.deviation_m),
            "deviation_deg": math.degrees(self.deviation_rad),
        }


def via_points_of(robot, volumes, evaluation):
    """The via-points of an evaluation, each checked against its volume by FK."""
    points = []
    times = evaluation.trajectory.via_times
    for index, (volume, q, u) in enumerate(zip(volumes, evaluation.q, evaluation.u)):
        X_WG = robot.tool_pose(q)
        X_nominal = volume.nominal_pose
        points.append(
            ViaPoint(
                index=index,
                time=float(times[index]),
                q=np.array(q),
                position=X_WG.translation(),
                quaternion_wxyz=X_WG.rotation().ToQuaternion().wxyz(),
                inside=volume.contains(X_WG),
                deviation_m=float(np.linalg.norm(X_WG.translation() - X_nominal.translation())),
                deviation_rad=angle_between(
                    X_WG.rotation().matrix()[:, 2], X_nominal.rotation().matrix()[:, 2]
                ),
                u=np.array(u),
            )
        )
    return points


@dataclass(frozen=True)
class Result:
    """What :func:`drakerelax.optimize` returns: the best path found on any stop.

    Costs are in ``units`` (rad/s³ for the jerk costs); times in s.
    """

    scenario: object  #: the Scenario optimised (name, robot, volumes, limits)
    method: str  #: the search method ("rubber_band", ...)
    cost_name: str
    units: str
    initial_cost: float
    cost: float
    history: list  #: best feasible cost after each iteration (first the initial cost)
    iterations: int
    evaluations: int
    wall_time_s: float
    trajectory: object  #: JointTrajectory of the best path
    via_points: list  #: ViaPoint per volume
    feasibility: object  #: Feasibility: joint limits on the sample grid
    duration_s: float
    sample_rate_hz: float
    stopped_by: StopReason = StopReason.ITERATIONS
    initial_trajectory: object = None
    initial_via_points: list = None
    initial_feasibility: object = None
    motion_law: object = None  #: the law of the best path
    initial_motion_law: object = None  #: the scenario's law (bound to the nominal path)
    motion_law_history: list = None  #: case B: cost after each law-search sweep
    ik_solves: int = 0
    #: Analytic Jacobians taken by minimax (each besides ``evaluations``).
    jacobians: int = 0
    #: Speed envelopes (drakerelax.check.Envelope) of the final and the initial path
    #: under their laws; None on the intermediate results given to callbacks.
    envelope: object = None
    initial_envelope: object = None
    #: Approach + motion + retract (drakerelax.trajectory.Program); when set, save()
    #: writes the whole program to trajectory.csv with a ``segment`` column.
    program: object = None
    #: Clearance (drakerelax.check.clearance.Clearance) of the final and the initial path,
    #: from Drake's scene graph on every sample, when the scenario keeps a clearance.
    clearance: object = None
    initial_clearance: object = None
    #: What the search says of how it ran (e.g. a smooth model for a non-max cost).
    notes: list = field(default_factory=list)
    #: Joint bounds that no model or scenario gave (e.g. ["acceleration"]): ``feasible``
    #: says nothing of them.
    unchecked: list = field(default_factory=list)
    #: An infeasible start's restoration phase: ``{"cost", "violation"}`` of the best
    #: path after each iteration before a feasible one was found (``history`` follows).
    restoration_history: list = field(default_factory=list)

    @property
    def reduction(self):
        """initial cost / cost (≥ 1)."""
        return self.initial_cost / self.cost if self.cost > 0 else math.inf

    @property
    def feasible(self):
        return self.feasibility.ok

    def with_program(self, program):
        """This result with a robot program (approach, motion, retract) attached."""
        return replace(self, program=program)

    def summary(self):
        """The contents of summary.json."""
        return outputs.summary(self)

    def trajectory_csv(self):
        return outputs.trajectory_csv(self)

    def save(self, out_dir):
        """Write summary.json, trajectory.csv, via_points.json and parameters.json into
        ``out_dir``."""
        return outputs.save(self, out_dir)

    def export(self, path, format="ros2", rate_hz=None, *, topic=None):
        """Write the trajectory (the whole program when one is attached) as a robot
        program: ``format`` (any case) "ros2" (trajectory_msgs/msg/JointTrajectory YAML),
        "rosbag2" (a bag folder with that message on ``topic``, default
        /joint_trajectory_controller/joint_trajectory) or "urscript" (movej, then servoj
        every period); ``rate_hz`` defaults to the saved sample rate (ros2, rosbag2) or
        500 Hz (urscript). It is rendered from the very files :meth:`save` writes (see
        :mod:`drakerelax.io.program`). Returns the path (a folder gets the format's
        default name inside it)."""
        from drakerelax.io.program import export_result

        return export_result(self, path, format, rate_hz, topic=topic)
