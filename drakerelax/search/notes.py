"""What a run says of its start and of its problem: the notes before the search (the IK
path taken, an infeasible nominal path, a colliding start, meshes seen as hulls), the
joint bounds nothing gave, and the never-worse rule applied to the search's best path."""

from drakerelax.check.limits import unchecked_bounds, unchecked_note
from drakerelax.search.core import relative_excess


def never_worse(run, start, final, units):
    """Return a path costlier than the start only when it is feasible and the start is
    not (a colliding start freed, say); otherwise the start, with a note saying why."""
    best = run.best
    if best is start or not best.cost > start.cost:
        return
    best_ok, start_ok = final(best)[1].ok, final(start)[1].ok
    figures = f"{start.cost:.6g} → {best.cost:.6g} {units}"
    if best_ok and not start_ok:
        run.notes.append(
            f"kept a path costlier than the start ({figures}): it is feasible and the start is not"
        )
        return
    why = "it is not feasible either" if not best_ok else "the start is feasible too"
    still = collision_note(final(best)[0], "it")
    run.notes.append(
        f"returned the start: the search's best path costs more ({figures}) and {why}"
        + (f" ({still})" if still and not best_ok else "")
    )
    run.best = start
    if run.history and start.feasibility.ok:
        run.history[-1] = start.cost  # the last entry is what is returned


def collision_note(clearance, what):
    """``what`` collides: the pair, its distance and margin; "" when it keeps them."""
    if clearance is None:
        return ""
    from drakerelax.check.clearance import TOL_M

    k = clearance.worst
    if not clearance.excess[k] < -TOL_M:
        return ""
    against = "the robot against itself" if clearance.is_self_pair else "an obstacle"
    return (
        f"{what} collides: {clearance.pairs[k][0]} – {clearance.pairs[k][1]} at "
        f"{1e3 * clearance.distance[k]:.2f} mm, below its margin {1e3 * clearance.margin:.0f} mm "
        f"({against}), at t = {clearance.t[k]:.3f} s"
    )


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


def unchecked(scenario):
    unchecked = getattr(scenario, "unchecked", None)
    return unchecked_bounds(scenario.robot) if unchecked is None else unchecked


def scenario_notes(scenario, evaluator):
    """What a result says of the problem itself: the joint bounds it could not be
    checked against, a redundant arm's searched joint, and the collision spheres
    generated for the search."""
    notes = [unchecked_note(kind) for kind in unchecked(scenario)]
    if getattr(scenario, "redundancy_note", None):
        notes.append(scenario.redundancy_note)
    if evaluator.clearance is not None:
        note = evaluator.clearance.model.geometry.note()
        if note:
            notes.append(note)
    return notes
