"""Input checks shared by the model classes (volumes, motion laws) and the scenario.

Each raises the given error class (``DrakeRelaxError`` by default) with a one-line
message that starts with ``what``, the key at fault.
"""

import math

import numpy as np

from drakerelax.errors import DrakeRelaxError
from drakerelax.limits import quote


def number(value, what, error=DrakeRelaxError):
    """``value`` as a finite float."""
    try:
        value = float(value)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{what}: expected a number, got {quote(value)}") from None
    if not math.isfinite(value):
        raise error(f"{what}: must be a finite number, got {value}")
    return value


def positive(value, what, error=DrakeRelaxError):
    """``value`` as a float, if it is finite and > 0."""
    value = number(value, what, error)
    if not value > 0:
        raise error(f"{what}: must be positive, got {value}")
    return value


def non_negative(value, what, error=DrakeRelaxError):
    """``value`` as a float, if it is finite and ≥ 0."""
    value = number(value, what, error)
    if not value >= 0:
        raise error(f"{what}: must be non-negative, got {value}")
    return value


def vector3(v, what, error=DrakeRelaxError):
    """``v`` as an array of 3 finite floats."""
    try:
        v = np.asarray(v, float).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{what}: expected 3 finite numbers") from None
    if v.size != 3 or not np.all(np.isfinite(v)):
        raise error(f"{what}: expected 3 finite numbers")
    return v


def unit(v, what, error=DrakeRelaxError):
    """``v`` normalised, if it is a finite non-zero vector."""
    v = np.asarray(v, float)
    norm = np.linalg.norm(v)
    if not np.isfinite(norm) or norm < 1e-12:
        raise error(f"{what}: must be a non-zero vector")
    return v / norm
