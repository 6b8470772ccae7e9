"""What a report is drawn from: a result and the scenario it was optimised from."""

from drakerelax.errors import DrakeRelaxError


def scenario_of(result, scenario=None):
    """``scenario``, or the one the result keeps, checked against the result."""
    scenario = scenario if scenario is not None else getattr(result, "scenario", None)
    if scenario is None:
        raise DrakeRelaxError(
            "report: the result does not keep its scenario; pass "
            "write_report(result, path, scenario=...)"
        )
    if len(scenario.volumes) != len(result.via_points):
        raise DrakeRelaxError(
            f"report: the scenario has {len(scenario.volumes)} via-volumes "
            f"but the result {len(result.via_points)} via-points"
        )
    return scenario
