"""One-call assertions for a user's pytest suite: :func:`check_result` then the
report's ``assert_*`` method; each returns the report."""

from drakerelax.testing.checks import check_result


def assert_feasible(scenario, out_dir, require=None):
    """:func:`check_result` then :meth:`CheckReport.assert_feasible`; returns the report.
    ``require``: joint bounds (``"acceleration"``, ...) whose absence fails the check;
    without, an absent bound is a warning (:class:`UncheckedBoundWarning`)."""
    report = check_result(scenario, out_dir, require)
    report.assert_feasible()
    return report


def assert_inside(scenario, out_dir):
    """:func:`check_result` then :meth:`CheckReport.assert_inside`; returns the report."""
    report = check_result(scenario, out_dir)
    report.assert_inside()
    return report


def assert_cost_at_most(scenario, out_dir, limit):
    """:func:`check_result` then :meth:`CheckReport.assert_cost_at_most`."""
    report = check_result(scenario, out_dir)
    report.assert_cost_at_most(limit)
    return report


def assert_clearance(scenario, out_dir, min_distance=None):
    """:func:`check_result` then :meth:`CheckReport.assert_clearance`."""
    report = check_result(scenario, out_dir)
    report.assert_clearance(min_distance)
    return report
