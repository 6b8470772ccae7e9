"""The drakerelax pytest plugin (registered through the ``pytest11`` entry point, so it
is active wherever drakerelax is installed).

Fixture ``drakerelax_check``: :func:`drakerelax.testing.check_result`, so a feasibility
suite needs no import::

    def test_weld_seam(drakerelax_check):
        report = drakerelax_check("weld.yaml", "results/weld")
        report.assert_feasible()
        report.assert_inside()
        report.assert_cost_at_most(12.0)

Loading the plugin imports nothing heavy: drakerelax (and Drake) load when a test first
uses the fixture.
"""

import pytest


def pytest_report_header(config):
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"drakerelax: {version('drakerelax')}"
    except PackageNotFoundError:  # pragma: no cover
        return None


@pytest.fixture
def drakerelax_check():
    """``check(scenario, out_dir) -> CheckReport``: re-derive a saved result."""
    from drakerelax.testing import check_result

    return check_result
