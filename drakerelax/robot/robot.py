"""The robot: a Drake ``RobotDiagram`` (plant + scene graph) with a welded base, a tool
frame G and its limits.

Drake parses the model (URDF, SDF or xacro; a file path or a ``package://`` URL;
:mod:`drakerelax.robot.resources`) and owns the kinematics; a scenario's tool is welded
on (:mod:`drakerelax.robot.tool`); :meth:`Robot.tool_poses` evaluates the same serial
chain as batched numpy products (:mod:`drakerelax.robot.chain`).
"""

import numpy as np
from pydrake.math import RigidTransform
from pydrake.planning import RobotDiagramBuilder

from drakerelax.errors import ModelError
from drakerelax.limits import quote
from drakerelax.robot.analytic_ik import OrthoParallelIK
from drakerelax.robot.chain import chain_poses, chain_positions, position_steps, serial_chain
from drakerelax.robot.obstacles import add_obstacles
from drakerelax.robot.resources import add_model, resolve_model
from drakerelax.robot.tool import add_tool

#: Via-point IK solvers (``Robot.ik``, the scenario's ``robot.ik``).
IK_SOLVERS = ("auto", "analytic", "drake")
#: The default over-cover bound (m) of the collision spheres the clearance check
#: generates for geometry that is not spheres (``robot.sphere_tolerance``).
SPHERE_TOLERANCE_M = 0.01


class Robot:
    """A robot model with its base welded to the world and a chosen tool frame.

    Parameters
    ----------
    model : str or Path
        URDF/SDF/xacro file path or ``package://drakerelax/robots/<name>.urdf``.
    tool_frame : str
        Name of the tool frame G; its +z axis is the approach axis.
    base_frame : str
        Frame welded to the world.
    acceleration_limits : array-like, shape (nq,), optional
        Joint acceleration limits (rad/s², m/s² for prismatic joints). When omitted,
        those in the model are used; a model without any has none (inf).
    X_WB : RigidTransform, optional
        Pose of the base frame in the world (identity by default).
    ik : {"auto", "analytic", "drake"}
        Via-point IK solver: the closed form (:attr:`analytic_ik`) when the arm qualifies
        ("auto"), always ("analytic"; ModelError saying why when it does not qualify), or
        Drake's InverseKinematics ("drake").
    obstacles : sequence of Obstacle, optional
        Fixed obstacles of the workcell (:mod:`drakerelax.robot.obstacles`), registered
        on the world body for the clearance queries.
    tool : Tool, optional
        A tool frame (and tool model) welded to a frame of the robot
        (:mod:`drakerelax.robot.tool`); ``tool_frame`` defaults to its name.
    packages : dict, optional
        ``{package_name: folder}`` for the model's ``package://`` URLs and ``$(find)``
        (:mod:`drakerelax.robot.packages`).
    xacro_args : dict, optional
        The ``<xacro:arg>`` values of a ``.xacro`` model.
    sphere_tolerance : float
        How far (m) the clearance check's spheres may reach beyond a collision shape
        that is not a sphere (:mod:`drakerelax.check.sphere_cover`).
    """

    def __init__(
        self,
        model,
        tool_frame,
        base_frame="base_link",
        acceleration_limits=None,
        X_WB=None,
        ik="auto",
        obstacles=(),
        tool=None,
        packages=None,
        xacro_args=None,
        sphere_tolerance=SPHERE_TOLERANCE_M,
    ):
        #: The model as loaded: a package:// URL or an absolute file path.
        self.model = resolve_model(model)
        #: ``{package: folder}`` and the xacro arguments the model is loaded with.
        self.packages, self.xacro_args = dict(packages or {}), dict(xacro_args or {})
        #: The scenario's tool (a Tool), or None.
        self.tool = tool
        #: Name of the frame welded to the world, and its pose there.
        self.base_frame_name = base_frame
        self.X_WB = X_WB if X_WB is not None else RigidTransform()
        # One diagram: the plant with its scene graph, so that the model's collision
        # geometry is registered and signed-distance queries work.
        builder = RobotDiagramBuilder(time_step=0.0)
        self.plant = builder.plant()
        self._instances = self.add_to(self.plant)
        if tool_frame is None and tool is None:
            raise ModelError("robot.tool_frame: missing (or give robot.tool)")
        self.tool_frame = self._frame("robot.tool_frame", tool_frame or tool.name)
        #: m: the bound of generated collision spheres beyond the geometry they cover.
        self.sphere_tolerance = _sphere_tolerance(sphere_tolerance)
        #: The scenario's obstacles (the model's own world-welded geometry comes too).
        self.obstacles = tuple(obstacles)
        add_obstacles(self.plant, self.obstacles)
        #: The RobotDiagram (plant + scene graph) and its root context.
        self.diagram = builder.Build()
        self.scene_graph = self.diagram.scene_graph()
        self.diagram_context = self.diagram.CreateDefaultContext()
        #: The plant's context inside :attr:`diagram_context`.
        self.context = self.plant.GetMyMutableContextFromRoot(self.diagram_context)
        #: Names of the collision geometries that are meshes: Drake's signed distances
        #: (the final clearance check) treat each as its convex hull.
        self.collision_meshes = _collision_meshes(self.plant, self.scene_graph)

        self.num_positions = self.plant.num_positions()
        if self.num_positions == 0:
            raise ModelError(f"robot.model: {self.model} has no movable joints")
        self.joint_names = self._position_names()
        self.position_lower = np.asarray(self.plant.GetPositionLowerLimits(), float)
        self.position_upper = np.asarray(self.plant.GetPositionUpperLimits(), float)
        self.velocity_limits = np.minimum(
            np.abs(self.plant.GetVelocityLowerLimits()), np.abs(self.plant.GetVelocityUpperLimits())
        )
        if acceleration_limits is None:
            self.acceleration_limits = np.minimum(
                np.abs(self.plant.GetAccelerationLowerLimits()),
                np.abs(self.plant.GetAccelerationUpperLimits()),
            )
        else:
            self.acceleration_limits = self.check_joint_vector(
                "robot.acceleration_limits", acceleration_limits, positive=True
            )
        #: rad/s³ (m/s³), for jerk-limited joint moves; none (inf) unless the scenario gives them.
        self.jerk_limits = np.full(self.num_positions, np.inf)
        self._chain = serial_chain(self.plant, self.tool_frame)
        self.ik = ik

    # -- inverse kinematics -----------------------------------------------------------
    @property
    def ik(self):
        """The via-point IK solver: "auto", "analytic" or "drake"."""
        return self._ik

    @ik.setter
    def ik(self, value):
        if value not in IK_SOLVERS:
            raise ModelError(f"robot.ik: unknown solver '{value}' (known: {', '.join(IK_SOLVERS)})")
        if value == "analytic" and self.analytic_ik is None:
            raise ModelError(f"robot.ik: {self.analytic_ik_reason}")
        self._ik = value

    @property
    def analytic_ik(self):
        """The closed-form :class:`OrthoParallelIK` of this arm, or None when it does not
        qualify (:attr:`analytic_ik_reason` says why). Built once, on first use."""
        return self._analytic()[0]

    @property
    def analytic_ik_reason(self):
        """Why the arm has no closed-form IK (one line), or None when it has one."""
        return self._analytic()[1]

    def locked_ik(self, joint_index):
        """The closed form of this 7-joint arm with joint ``joint_index`` locked
        (:mod:`drakerelax.robot.locked_ik`), or None when the other six do not qualify
        (:meth:`locked_ik_reason` says why). Built once per joint, on first use."""
        return self._locked(joint_index)[0]

    def locked_ik_reason(self, joint_index):
        """Why the arm with that joint locked has no closed form (one line), or None."""
        return self._locked(joint_index)[1]

    def _locked(self, joint_index):
        cache = self.__dict__.setdefault("_locked_cache", {})
        if joint_index not in cache:
            from drakerelax.robot.locked_ik import locked_joint_ik

            try:
                cache[joint_index] = (locked_joint_ik(self, joint_index), None)
            except ModelError as error:
                cache[joint_index] = (None, str(error))
        return cache[joint_index]

    def _analytic(self):
        if not hasattr(self, "_analytic_cache"):
            try:
                self._analytic_cache = (OrthoParallelIK.closed_form(self), None)
            except ModelError as error:
                self._analytic_cache = (None, str(error))
        return self._analytic_cache

    @property
    def ik_solver(self):
        """The solver the via-points take: "analytic" (the closed form) or "drake"."""
        return "analytic" if self.ik != "drake" and self.analytic_ik is not None else "drake"

    # -- construction helpers -------------------------------------------------------
    def add_to(self, plant, prefix=""):
        """Parse this robot's model (and tool model) into ``plant``, weld its base frame
        to the world at :attr:`X_WB` and add the tool frame, as this robot's own plant
        has them; return the model instances. ``prefix`` scopes the names (the report's
        ghost copy)."""
        instances = add_model(plant, self.model, prefix, self.packages, self.xacro_args)
        base = _find_frame(plant, instances, "robot.base_frame", self.base_frame_name)
        plant.WeldFrames(plant.world_frame(), base, self.X_WB)
        if self.tool is not None:
            parent = _find_frame(plant, instances, "robot.tool.parent", self.tool.parent)
            added = []
            if self.tool.model is not None:
                scope = f"{prefix}::tool" if prefix else "tool"
                added = add_model(plant, self.tool.model, scope, self.packages)
            add_tool(plant, self.tool, parent, added)
            instances = list(instances) + list(added)
        return instances

    def _frame(self, key, name):
        return _find_frame(self.plant, self._instances, key, name)

    def frame_names(self):
        """Names of all frames of the model (without Drake's internal ``__model__`` frames)."""
        return _frame_names(self.plant, self._instances)

    def _position_names(self):
        names = [""] * self.num_positions
        for index in self.plant.GetJointIndices():
            joint = self.plant.get_joint(index)
            for k in range(joint.num_positions()):
                suffix = f"_{k}" if joint.num_positions() > 1 else ""
                names[joint.position_start() + k] = joint.name() + suffix
        for name in names:
            # A name goes into trajectory.csv's header and into robot programs: no
            # line break, control character or comma (the CSV's delimiter) may hide in it.
            if not name.isprintable() or "," in name or len(name) > 200:
                raise ModelError(
                    f"robot.model: joint name {quote(name)} holds a line break, a control "
                    "character or a comma (or is longer than 200 characters)"
                )
        return names

    def check_joint_vector(self, key, values, positive=False):
        """Validate a per-joint vector given by the user; return it as a float array."""
        try:
            values = np.asarray(values, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ModelError(f"{key}: expected {self.num_positions} numbers") from None
        if values.size != self.num_positions:
            raise ModelError(
                f"{key}: expected {self.num_positions} values (one per joint: "
                f"{', '.join(self.joint_names)}), got {values.size}"
            )
        if not np.all(np.isfinite(values)):
            raise ModelError(f"{key}: values must be finite")
        if positive and np.any(values <= 0):
            bad = int(np.flatnonzero(values <= 0)[0])
            raise ModelError(
                f"{key}: value for joint {self.joint_names[bad]} must be "
                f"positive, got {values[bad]:g}"
            )
        return values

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
            return (
                np.array([X.rotation().matrix() for X in poses]),
                np.array([X.translation() for X in poses]),
            )
        return chain_poses(self._chain, Q)

    def tool_positions(self, Q):
        """Tool-point positions p_WG, shape (N, 3), for configurations Q (N, nq).

        Position only (no rotation matrices): the trajectory builder's arc length needs
        nothing more, on thousands of configurations per path."""
        Q = np.atleast_2d(np.asarray(Q, float))
        if self._chain is None:
            return self.tool_poses(Q)[1]
        steps = self.__dict__.get("_position_steps")
        if steps is None:
            steps = self._position_steps = position_steps(self._chain)
        return chain_positions(steps, Q)

    def within_position_limits(self, q, tol=0.0):
        q = np.asarray(q, float)
        return bool(
            np.all(q >= self.position_lower - tol) and np.all(q <= self.position_upper + tol)
        )


def _find_frame(plant, instances, key, name):
    """The frame ``name`` of one of ``instances`` (else of the plant); ModelError naming
    ``key`` and the frames there are."""
    for instance in instances:
        if plant.HasFrameNamed(name, instance):
            return plant.GetFrameByName(name, instance)
    if plant.HasFrameNamed(name):
        return plant.GetFrameByName(name)
    raise ModelError(
        f"{key}: unknown frame '{name}'; the model has: {', '.join(_frame_names(plant, instances))}"
    )


def _frame_names(plant, instances):
    from pydrake.multibody.tree import FrameIndex

    names = []
    for i in range(plant.num_frames()):
        frame = plant.get_frame(FrameIndex(i))
        if frame.model_instance() in instances and not frame.name().startswith("_"):
            if frame.name() not in names:
                names.append(frame.name())
    return names


def _collision_meshes(plant, scene_graph):
    """``body: geometry`` of each mesh among the robot's collision geometry."""
    from pydrake.geometry import Convex, Mesh, Role

    inspector = scene_graph.model_inspector()
    return [
        f"{plant.GetBodyFromFrameId(inspector.GetFrameId(g)).name()}: {inspector.GetName(g)}"
        for g in inspector.GetAllGeometryIds(Role.kProximity)
        if isinstance(inspector.GetShape(g), (Mesh, Convex))
    ]


def _sphere_tolerance(value):
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ModelError("robot.sphere_tolerance: expected a number (m)") from None
    if not 1e-4 <= value <= 1.0:
        raise ModelError(f"robot.sphere_tolerance: must be in [0.0001, 1] m, got {value:g}")
    return value
