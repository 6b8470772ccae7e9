"""Checks that re-derive a saved result from its files and the robot model, for the
user's own pytest suite (and ``drakerelax check SCENARIO OUT_DIR``): :func:`check_result`
(:mod:`~drakerelax.testing.checks`), the :class:`CheckReport` it returns
(:mod:`~drakerelax.testing.report`), one-call assertions
(:mod:`~drakerelax.testing.asserts`) and the pytest plugin
(:mod:`~drakerelax.testing.plugin`, the fixture ``drakerelax_check``).

The names load on first use: the plugin, which pytest loads in every run wherever
drakerelax is installed, imports nothing heavy.
"""

import importlib

#: Each public name and the module that defines it.
_PUBLIC = {
    "COST_RTOL": "drakerelax.testing.checks",
    "LIMIT_RTOL": "drakerelax.testing.checks",
    "check_result": "drakerelax.testing.checks",
    "clearance_hook": "drakerelax.testing.checks",
    "read_trajectory_csv": "drakerelax.testing.checks",
    "rederive_cost": "drakerelax.testing.checks",
    "CheckReport": "drakerelax.testing.report",
    "Clearance": "drakerelax.testing.report",
    "Finding": "drakerelax.testing.report",
    "UncheckedBoundWarning": "drakerelax.testing.report",
    "ViaPointCheck": "drakerelax.testing.report",
    "Violation": "drakerelax.check.limits",
    "assert_clearance": "drakerelax.testing.asserts",
    "assert_cost_at_most": "drakerelax.testing.asserts",
    "assert_feasible": "drakerelax.testing.asserts",
    "assert_inside": "drakerelax.testing.asserts",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name):
    if name not in _PUBLIC:
        raise AttributeError(f"module 'drakerelax.testing' has no attribute {name!r}")
    return getattr(importlib.import_module(_PUBLIC[name]), name)


def __dir__():
    return __all__
