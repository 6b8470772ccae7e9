"""``robot.redundancy: {joint, tolerance_deg}``: a redundant arm's self-motion searched.

The named joint's value at each via-point becomes the last parameter of that via-point's
volume (:class:`~drakerelax.volumes.redundant_joint.WithRedundantJoint`), within
±``tolerance_deg`` of its value in the *seed chain*: the chain of IK solutions over the
nominal poses from ``q_seed`` that holds the joint at ``q_seed``'s value, via-point after
via-point; where the arm cannot reach a pose with the joint there, the joint is freed
for that via-point (Drake's IK over all joints, warm-started) and the chain holds its
new value from then on. The initial path is that chain; the search methods move the
new coordinates as they move the volumes' own. Via-point IK solves the other joints
with it held: in closed form when they form an OPW arm with it locked (a joint before
or after all the others), else by Drake's IK with the joint pinned.
"""

import math

from drakerelax.errors import IKError, ScenarioError
from drakerelax.robot.ik import solve_via_point
from drakerelax.volumes.redundant_joint import WithRedundantJoint


def check_redundancy(robot, spec):
    """The joint's index and the tolerance (rad) of ``robot.redundancy``, checked."""
    where = "robot.redundancy"
    if robot.num_positions < 7:
        raise ScenarioError(
            f"{where}: the model has {robot.num_positions} joints; a redundant arm has 7 or more"
        )
    if spec.joint not in robot.joint_names:
        raise ScenarioError(
            f"{where}.joint: unknown joint '{spec.joint}' (the model has: "
            f"{', '.join(robot.joint_names)})"
        )
    joint = robot.joint_names.index(spec.joint)
    if robot.plant.GetJointByName(spec.joint).type_name() != "revolute":
        raise ScenarioError(f"{where}.joint: '{spec.joint}' is not a revolute joint")
    tolerance = spec.tolerance_deg
    if not (math.isfinite(tolerance) and 0.0 <= tolerance <= 180.0):
        raise ScenarioError(f"{where}.tolerance_deg: must be in [0, 180], got {tolerance:g}")
    return joint, math.radians(tolerance)


def redundant_volumes(robot, volumes, q_seed, spec, ik="auto"):
    """The volumes with the joint's coordinate added, and one line on how IK solves them.

    Parameters
    ----------
    robot : Robot
    volumes : list of ViaVolume
    q_seed : ndarray, shape (nq,)
    spec : RedundancySpec
    ik : str
        The scenario's ``robot.ik``: "analytic" insists on the closed form.

    Returns
    -------
    (list of WithRedundantJoint, str)
    """
    joint, tolerance = check_redundancy(robot, spec)
    locked, reason = robot.locked_ik(joint), robot.locked_ik_reason(joint)
    if ik == "analytic" and locked is None:
        raise ScenarioError(f"robot.ik: {reason}")
    low, high = robot.position_lower[joint], robot.position_upper[joint]
    value, q, centres = min(max(float(q_seed[joint]), low), high), q_seed, []
    for index, volume in enumerate(volumes):
        held = WithRedundantJoint(volume, joint, spec.joint, value, 0.0, 0.0)
        try:
            q = solve_via_point(robot, held, held.nominal_parameters, q, index)
        except IKError:
            try:  # the joint freed here: all joints by Drake's IK, warm-started
                q = solve_via_point(robot, volume, volume.nominal_parameters, q, index)
            except IKError as error:
                raise ScenarioError(f"robot.redundancy: the seed chain breaks: {error}") from None
            value = float(q[joint])
        centres.append(value)
    wrapped = [
        WithRedundantJoint(
            v, joint, spec.joint, c, max(-tolerance, low - c), min(tolerance, high - c)
        )
        for v, c in zip(volumes, centres)
    ]
    how = (
        "the other six in closed form (an OPW arm with it locked)"
        if locked is not None and ik != "drake"
        else "the others by Drake's IK with it pinned"
        + (f" ({reason.removeprefix('analytic IK: ')})" if reason and ik != "drake" else "")
    )
    note = (
        f"robot.redundancy: {spec.joint} searched at each via-point within "
        f"±{spec.tolerance_deg:g}° of the seed chain; {how}"
    )
    return wrapped, note
