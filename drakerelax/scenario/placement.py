"""The placement search's keys checked: ``robot.base_region`` (where the base may stand)
and ``placement`` (the search's settings), each error one line naming the key."""

import numpy as np

from drakerelax.errors import ScenarioError, vector3


def _vec3(v, where):
    return vector3(v, where, ScenarioError)


#: The objectives of the placement search (drakerelax.search.placement).
PLACEMENT_OBJECTIVES = ("cost", "min_duration", "both")
#: At most this many placement samples per file.
MAX_PLACEMENT_SAMPLES = 4096


def build_base_region(spec):
    """``robot.base_region`` checked: (position_min, position_max, yaw_deg) as arrays, or
    None."""
    region = spec.robot.base_region
    if region is None:
        return None
    low = _vec3(region.position_min, "robot.base_region.position_min")
    high = _vec3(region.position_max, "robot.base_region.position_max")
    for k in np.flatnonzero(low > high):
        raise ScenarioError(
            f"robot.base_region.position_min: {'xyz'[k]} = {low[k]:g} m is above "
            f"position_max's {high[k]:g} m"
        )
    yaw = np.asarray(region.yaw_deg, float)
    if yaw.shape != (2,):
        raise ScenarioError(
            f"robot.base_region.yaw_deg: expected [min, max], got {len(region.yaw_deg)} numbers"
        )
    if not (-180.0 <= yaw[0] <= yaw[1] <= 180.0):
        raise ScenarioError(
            f"robot.base_region.yaw_deg: need -180 ≤ min ≤ max ≤ 180, got [{yaw[0]:g}, {yaw[1]:g}]"
        )
    return low, high, yaw


def check_placement(spec):
    """``placement`` checked (it needs ``robot.base_region``); the spec or None."""
    p = spec.placement
    if p is None:
        return None
    if spec.robot.base_region is None:
        raise ScenarioError("placement: needs robot.base_region (where the base may stand)")
    if p.objective not in PLACEMENT_OBJECTIVES:
        raise ScenarioError(
            f"placement.objective: unknown objective '{p.objective}' "
            f"(known: {', '.join(PLACEMENT_OBJECTIVES)})"
        )
    if not 1 <= p.samples <= MAX_PLACEMENT_SAMPLES:
        raise ScenarioError(
            f"placement.samples: must be in [1, {MAX_PLACEMENT_SAMPLES}], got {p.samples}"
        )
    if p.max_evaluations < 1:
        raise ScenarioError(f"placement.max_evaluations: must be ≥ 1, got {p.max_evaluations}")
    if not 0 <= p.refine_rounds <= 20:
        raise ScenarioError(f"placement.refine_rounds: must be in [0, 20], got {p.refine_rounds}")
    return p
