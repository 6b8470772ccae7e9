"""The robot: a Drake MultibodyPlant with a welded base, a tool frame G and its limits.

Drake parses the model (URDF or SDF, a file path or a ``package://`` URL into the bundled
models) and owns the kinematics. The trajectory builder needs the tool pose on dense
grids of thousands of configurations, where one ``CalcRelativeTransform`` per
configuration costs more than the whole rest of an evaluation. So, for the common case
of a serial chain of revolute, prismatic and fixed joints between world and tool,
:meth:`Robot.tool_poses` evaluates the very same chain -- joint frames, axes and fixed
offsets read from the finalised plant -- as batched numpy products. The test suite
checks it against the plant's own forward kinematics.
"""

from importlib import resources
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from drakerelax.errors import ModelError

PACKAGE_NAME = "drakerelax"


def models_dir():
    """The folder of bundled models (``package://drakerelax/...``).

    Installed, it is the package ``drakerelax.models``. Imported from a source checkout
    (``python -m pytest`` at the top of the repository puts the checkout first on the
    path), it is the checkout's top-level ``models/`` folder, which the installed
    package maps to ``drakerelax.models``.
    """
    try:
        return Path(str(resources.files("drakerelax.models")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[1] / "models"


def resolve_model(model, relative_to=None):
    """Return a ``package://`` URL as it is, or an existing file path as an absolute path.

    A relative path is taken relative to ``relative_to`` (the scenario file's folder).
    """
    model = str(model)
    if model.startswith("package://"):
        return model
    path = Path(model).expanduser()
    if not path.is_absolute() and relative_to is not None:
        path = Path(relative_to) / path
    if not path.is_file():
        raise ModelError(f"robot.model: file not found: {path}")
    return str(path.resolve())


class Robot:
    """A robot model with its base welded to the world and a chosen tool frame.

    Parameters
    ----------
    model : str or Path
        URDF/SDF file path or ``package://drakerelax/robots/<name>.urdf``.
    tool_frame : str
        Name of the tool frame G; its +z axis is the approach axis.
    base_frame : str
        Frame welded to the world.
    acceleration_limits : array-like, shape (nq,), optional
        Joint acceleration limits (rad/s², m/s² for prismatic joints). When omitted,
        those in the model are used; a model without any has none (inf).
    X_WB : RigidTransform, optional
        Pose of the base frame in the world (identity by default).
    """

    def __init__(self, model, tool_frame, base_frame="base_link", acceleration_limits=None,
                 X_WB=None):
        #: The model as loaded: a package:// URL or an absolute file path.
        self.model = resolve_model(model)
        #: Name of the frame welded to the world, and its pose there.
        self.base_frame_name = base_frame
        self.X_WB = X_WB if X_WB is not None else RigidTransform()
        self.plant = MultibodyPlant(time_step=0.0)
        parser = Parser(self.plant)
        parser.package_map().Add(PACKAGE_NAME, str(models_dir()))
        try:
            if self.model.startswith("package://"):
                instances = parser.AddModels(url=self.model)
            else:
                instances = parser.AddModels(file_name=self.model)
        except RuntimeError as error:
            first_line = str(error).strip().splitlines()[0] if str(error).strip() else ""
            raise ModelError(f"robot.model: cannot load {self.model}: {first_line}") from None
        self._instances = instances
        base = self._frame("robot.base_frame", base_frame)
        self.plant.WeldFrames(self.plant.world_frame(), base, self.X_WB)
        self.tool_frame = self._frame("robot.tool_frame", tool_frame)
        self.plant.Finalize()
        self.context = self.plant.CreateDefaultContext()

        self.num_positions = self.plant.num_positions()
        if self.num_positions == 0:
            raise ModelError(f"robot.model: {self.model} has no movable joints")
        self.joint_names = self._position_names()
        self.position_lower = np.asarray(self.plant.GetPositionLowerLimits(), float)
        self.position_upper = np.asarray(self.plant.GetPositionUpperLimits(), float)
        self.velocity_limits = np.minimum(np.abs(self.plant.GetVelocityLowerLimits()),
                                          np.abs(self.plant.GetVelocityUpperLimits()))
        if acceleration_limits is None:
            self.acceleration_limits = np.minimum(
                np.abs(self.plant.GetAccelerationLowerLimits()),
                np.abs(self.plant.GetAccelerationUpperLimits()))
        else:
            self.acceleration_limits = self.check_joint_vector(
                "robot.acceleration_limits", acceleration_limits, positive=True)
        #: rad/s³ (m/s³), for jerk-limited joint moves; none (inf) unless the scenario gives them.
        self.jerk_limits = np.full(self.num_positions, np.inf)
        self._chain = self._serial_chain()

    # -- construction helpers -------------------------------------------------------
    def _frame(self, key, name):
        for instance in self._instances:
            if self.plant.HasFrameNamed(name, instance):
                return self.plant.GetFrameByName(name, instance)
        if self.plant.HasFrameNamed(name):
            return self.plant.GetFrameByName(name)
        raise ModelError(f"{key}: unknown frame '{name}'; the model has: "
                         f"{', '.join(self.frame_names())}")

    def frame_names(self):
        """Names of all frames of the model (without Drake's internal ``__model__`` frames)."""
        from pydrake.multibody.tree import FrameIndex
        names = []
        for i in range(self.plant.num_frames()):
            frame = self.plant.get_frame(FrameIndex(i))
            if frame.model_instance() in self._instances and not frame.name().startswith("_"):
                if frame.name() not in names:
                    names.append(frame.name())
        return names

    def _position_names(self):
        names = [""] * self.num_positions
        for index in self.plant.GetJointIndices():
            joint = self.plant.get_joint(index)
            for k in range(joint.num_positions()):
                suffix = f"_{k}" if joint.num_positions() > 1 else ""
                names[joint.position_start() + k] = joint.name() + suffix
        return names

    def check_joint_vector(self, key, values, positive=False):
        """Validate a per-joint vector given by the user; return it as a float array."""
        try:
            values = np.asarray(values, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ModelError(f"{key}: expected {self.num_positions} numbers") from None
        if values.size != self.num_positions:
            raise ModelError(f"{key}: expected {self.num_positions} values (one per joint: "
                             f"{', '.join(self.joint_names)}), got {values.size}")
        if not np.all(np.isfinite(values)):
            raise ModelError(f"{key}: values must be finite")
        if positive and np.any(values <= 0):
            bad = int(np.flatnonzero(values <= 0)[0])
            raise ModelError(f"{key}: value for joint {self.joint_names[bad]} must be "
                             f"positive, got {values[bad]:g}")
        return values

    def _serial_chain(self):
        """The joints from the world to the tool as numpy data, or None when not serial.

        Each element is ``(kind, R, p, axis, index)``: a fixed transform (R, p) followed
        by a revolute ("R") or prismatic ("P") motion about/along ``axis`` driven by
        ``q[index]``; kind "F" is a fixed transform only.
        """
        plant = self.plant
        parent_joint = {}
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            parent_joint[int(joint.child_body().index())] = joint
        world = int(plant.world_body().index())
        body = self.tool_frame.body()
        joints = []
        while int(body.index()) != world:
            joint = parent_joint.get(int(body.index()))
            if joint is None:
                return None
            joints.append(joint)
            body = joint.parent_body()
        chain = []
        for joint in reversed(joints):
            X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
            X_CM = joint.frame_on_child().GetFixedPoseInBodyFrame()
            kind = joint.type_name()
            if kind == "weld":
                X = X_PF.multiply(joint.X_FM()).multiply(X_CM.inverse())
                chain.append(("F", X.rotation().matrix(), X.translation(), None, -1))
                continue
            if kind == "revolute":
                axis, letter = joint.revolute_axis(), "R"
            elif kind == "prismatic":
                axis, letter = joint.translation_axis(), "P"
            else:
                return None
            chain.append((letter, X_PF.rotation().matrix(), X_PF.translation(),
                          np.asarray(axis, float), joint.position_start()))
            X_MC = X_CM.inverse()
            chain.append(("F", X_MC.rotation().matrix(), X_MC.translation(), None, -1))
        X_BG = self.tool_frame.GetFixedPoseInBodyFrame()
        chain.append(("F", X_BG.rotation().matrix(), X_BG.translation(), None, -1))
        return _merge_fixed(chain)

    # -- kinematics -------------------------------------------------------------------
    def tool_pose(self, q):
        """Pose X_WG of the tool frame for one configuration, by the plant itself."""
        self.plant.SetPositions(self.context, np.asarray(q, float))
        return self.tool_frame.CalcPoseInWorld(self.context)

    def tool_poses(self, Q):
        """Tool poses for many configurations at once.

        Parameters
        ----------
        Q : array-like, shape (N, nq)

        Returns
        -------
        R_WG : ndarray, shape (N, 3, 3)
        p_WG : ndarray, shape (N, 3)
        """
        Q = np.atleast_2d(np.asarray(Q, float))
        if self._chain is None:  # not a serial chain: ask the plant, one at a time
            poses = [self.tool_pose(q) for q in Q]
            return (np.array([X.rotation().matrix() for X in poses]),
                    np.array([X.translation() for X in poses]))
        # Work in (3, 3, N) and (3, N) layouts: every matrix entry is one contiguous
        # array over the configurations, so each step is a few vector operations.
        n = Q.shape[0]
        R = np.broadcast_to(np.eye(3)[:, :, None], (3, 3, n))
        p = np.zeros((3, n))
        for kind, R_fixed, p_fixed, axis, index in self._chain:
            if np.any(p_fixed):
                p = p + np.einsum("ijn,j->in", R, p_fixed)
            if not np.array_equal(R_fixed, np.eye(3)):
                R = np.einsum("ijn,jk->ikn", R, R_fixed)
            if kind == "R":
                R = _rotate_about(R, axis, Q[:, index])
            elif kind == "P":
                p = p + np.einsum("ijn,j->in", R, axis) * Q[:, index]
        return np.moveaxis(R, 2, 0), p.T

    def tool_positions(self, Q):
        """Tool-point positions p_WG, shape (N, 3), for configurations Q (N, nq)."""
        return self.tool_poses(Q)[1]

    def within_position_limits(self, q, tol=0.0):
        q = np.asarray(q, float)
        return bool(np.all(q >= self.position_lower - tol) and np.all(q <= self.position_upper + tol))


def _merge_fixed(chain):
    """Fold consecutive fixed transforms into one, so each joint costs two products."""
    merged = []
    for kind, R, p, axis, index in chain:
        if merged and merged[-1][0] == "F":
            _, R0, p0, _, _ = merged[-1]
            merged[-1] = ("F", R0 @ R, p0 + R0 @ p, None, -1)
            if kind != "F":
                merged[-1] = (kind, merged[-1][1], merged[-1][2], axis, index)
        else:
            merged.append((kind, R, p, axis, index))
    return merged


def _rotate_about(R, axis, angles):
    """R · Rot(axis, angle) for N frames given as R of shape (3, 3, N).

    Joint axes are nearly always a coordinate axis of the joint frame; then the product
    only mixes two columns of R, which is several times faster than a batched matmul.
    """
    k = int(np.argmax(np.abs(axis)))
    if abs(abs(axis[k]) - 1.0) < 1e-15:
        angles = angles * np.sign(axis[k])
        i, j = (k + 1) % 3, (k + 2) % 3
        c, s = np.cos(angles), np.sin(angles)
        out = np.empty((3, 3, R.shape[2]))
        out[:, k] = R[:, k]
        out[:, i] = c * R[:, i] + s * R[:, j]
        out[:, j] = c * R[:, j] - s * R[:, i]
        return out
    return np.einsum("ijn,njk->ikn", R, _axis_angle_matrices(axis, angles))


def _axis_angle_matrices(axis, angles):
    """Rotation matrices about a unit ``axis`` for each angle (Rodrigues), shape (N, 3, 3)."""
    x, y, z = axis / np.linalg.norm(axis)
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    s = np.sin(angles)[:, None, None]
    c = np.cos(angles)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)
