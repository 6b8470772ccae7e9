"""What a user should know before a search starts, said on stderr and kept in the
result's notes (:func:`drakerelax.search.driver.optimize`)."""

from drakerelax.search.core import relative_excess


def start_notes(scenario, evaluator, initial):
    """What a user should know before the search: the IK path when ``auto`` did not take
    the closed form for a 6-joint arm, an infeasible nominal path with its worst
    violation, and collision meshes that the final check sees as convex hulls."""
    robot, notes = scenario.robot, []
    if robot.ik == "auto" and robot.num_positions == 6 and robot.ik_solver == "drake":
        reason = robot.analytic_ik_reason
        notes.append(f"ik: Drake's InverseKinematics, not the closed form: {reason}")
    violations = initial.feasibility.violations
    if violations:
        worst = max(violations, key=relative_excess)
        notes.append(
            f"the nominal path is infeasible ({len(violations)} violation"
            f"{'s' if len(violations) > 1 else ''}); the worst: {worst}"
        )
    if evaluator.clearance is not None and robot.collision_meshes:
        count = len(robot.collision_meshes)
        notes.append(
            f"clearance: {count} collision mesh{'es' if count > 1 else ''} "
            f"({', '.join(robot.collision_meshes[:3])}{', ...' if count > 3 else ''}) are "
            "checked as their convex hulls, as Drake's signed distances see them"
        )
    return notes
