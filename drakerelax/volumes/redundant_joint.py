"""A via-volume with one more search coordinate: a redundant arm's joint value there.

A 7-joint arm reaches a tool pose along a one-parameter self-motion. With
``robot.redundancy: {joint, tolerance_deg}`` the scenario names the joint that
parameterises it: its value at each via-point becomes the last coordinate of that
via-point's parameters, ``u = (u_volume, δ)``, the joint held at ``centre + δ`` with
``|δ| ≤ tolerance`` (and within the joint's limits). The centre is that joint's value in
the seed chain (:mod:`drakerelax.scenario.redundancy`). Via-point IK then solves the
other joints with this one pinned (:func:`drakerelax.robot.ik.solve_via_point`).

Everything else -- the pose, membership, IK constraints, drawing -- is the wrapped
volume's: the search methods see one more bounded coordinate through the common
parameter machinery, and nothing else changes.
"""

import numpy as np

from drakerelax.volumes.base import ViaVolume


class WithRedundantJoint(ViaVolume):
    """``volume`` plus the value of joint ``joint_index`` (plant position index).

    Parameters
    ----------
    volume : ViaVolume
    joint_index : int
        The redundant joint's index in q.
    joint_name : str
    centre : float
        The joint's value at δ = 0 (rad).
    lower, upper : float
        Bounds of δ (rad): ±tolerance, cut to the joint's limits.
    """

    def __init__(self, volume, joint_index, joint_name, centre, lower, upper):
        self.volume = volume
        self.joint_index, self.joint_name = int(joint_index), str(joint_name)
        self.centre = float(centre)
        self.lower = np.append(np.asarray(volume.lower, float), float(lower))
        self.upper = np.append(np.asarray(volume.upper, float), float(upper))
        self.parameter_names = list(volume.parameter_names) + [f"{joint_name}_offset"]

    @property
    def kind(self):
        return self.volume.kind

    @property
    def Spec(self):  # noqa: N802 (the volume types' attribute)
        return self.volume.Spec

    def __getattr__(self, name):
        # Anything else a volume type offers (a cone's apex, a ball's roll_free) is the
        # wrapped volume's. Private and dunder names are not, so copying and pickling
        # (before ``volume`` exists) never recurse.
        if name.startswith("_") or name == "volume":
            raise AttributeError(name)
        return getattr(self.volume, name)

    def joint_value(self, u):
        """The redundant joint's value (rad) at parameters ``u``."""
        return self.centre + float(np.asarray(u, float)[-1])

    def pose(self, u):
        return self.volume.pose(np.asarray(u, float)[:-1])

    @property
    def nominal_pose(self):
        return self.volume.nominal_pose

    def project(self, u):
        u = np.asarray(u, float)
        offset = min(max(u[-1], self.lower[-1]), self.upper[-1])
        return np.append(self.volume.project(u[:-1]), offset)

    def why_outside(self, X_WG, *args, **kwargs):
        return self.volume.why_outside(X_WG, *args, **kwargs)

    def add_constraints(self, ik, frame_G, frame_W):
        self.volume.add_constraints(ik, frame_G, frame_W)

    def glyphs(self, scale):
        return self.volume.glyphs(scale)

    def describe(self):
        return f"{self.volume.describe()} with {self.joint_name} free"
