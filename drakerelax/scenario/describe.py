"""A scenario in one line, for ``repr``: what it plans, on what, under which law and
checks (as Drake's and scipy's objects print what they hold, not their address)."""

from collections import Counter
from pathlib import Path


def scenario_repr(scenario):
    """``Scenario(name='...', robot=..., path=..., motion_law=..., ...)`` on one line."""
    robot = scenario.robot
    kinds = Counter(v.kind for v in scenario.volumes)
    path = " + ".join(f"{n} {kind}" for kind, n in kinds.items())
    law = scenario.motion_law
    parts = [
        f"name={scenario.name!r}",
        f"robot='{Path(str(robot.model)).name}' ({len(robot.joint_names)} joints, "
        f"tool {robot.tool_frame.name()!r})",
        f"path={len(scenario.volumes)} via-volumes ({path})",
        f"motion_law={law.describe()} T={law.duration:g} s",
        f"cost={scenario.cost_name!r} at {scenario.sample_rate_hz:g} Hz",
        f"method={scenario.optimizer.method or 'minimax'!r}",
    ]
    c = scenario.clearance
    if c is not None:
        obstacles = ", ".join(o.name for o in robot.obstacles) or "none"
        self_part = (
            f"self {1e3 * c.self_min_distance:g} mm" if c.self_collision else "self unchecked"
        )
        parts.append(f"clearance=obstacles {obstacles} {1e3 * c.min_distance:g} mm, {self_part}")
    seed = "robot.q_seed" if scenario.seed_choice is None else scenario.seed_choice.label
    parts.append(f"q_seed from {seed}")
    return f"Scenario({', '.join(parts)})"
