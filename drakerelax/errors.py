"""The errors drakerelax raises for bad input.

Every message is one line that names the key, frame or via-point at fault and says
what is wrong, so the command line can print it as it is (exit code 2).
"""

import enum
import math

from drakerelax.limits import one_line, quote


class DrakeRelaxError(ValueError):
    """Base class: bad input the user can fix.

    ``str()`` is always one line of bounded length, whatever a key or value quoted in
    the message holds (line breaks show as ``⏎``).
    """

    def __str__(self):
        return one_line(super().__str__())


class ModelError(DrakeRelaxError):
    """A robot model that cannot be loaded, or a frame or limit that does not fit it."""


class MotionLawError(DrakeRelaxError):
    """A motion law that is not monotone, does not start or end at rest, or cannot be built."""


class ScenarioError(DrakeRelaxError):
    """A scenario file with an unknown key, a wrong type or a value out of range."""


class IKError(DrakeRelaxError):
    """A via-point whose pose the robot cannot reach.

    Attributes
    ----------
    index : int
        Index of the via-point (0-based, in path order).
    reason : str
        Why the solve failed, in words.
    """

    def __init__(self, index, reason):
        self.index = index
        self.reason = reason
        super().__init__(f"via-point {index}: unreachable: {reason}")


class StopReason(str, enum.Enum):
    """Why a search stopped.

    The value is the code ``summary.json`` stores as ``stopped_by``; :attr:`message`
    (and ``str()``) says it in words.
    """

    ITERATIONS = "iterations"
    MIN_STEP = "min_step"
    CONVERGED = "converged"
    TRUST_REGION = "trust_region"
    EVALUATIONS = "evaluations"
    TIME_BUDGET = "time_budget"
    CALLBACK = "callback"
    INTERRUPTED = "interrupted"

    @property
    def message(self):
        return _STOP_MESSAGES[self]

    def __str__(self):
        return self.message

    def __format__(self, spec):
        return format(self.message, spec)


_STOP_MESSAGES = {
    StopReason.ITERATIONS: "the iteration limit was reached",
    StopReason.MIN_STEP: "every step fell below the minimum step",
    StopReason.CONVERGED: "the relative gain fell below its floor",
    StopReason.TRUST_REGION: "the trust region fell below its floor",
    StopReason.EVALUATIONS: "the evaluation budget was used up",
    StopReason.TIME_BUDGET: "the time budget ran out",
    StopReason.CALLBACK: "the callback asked to stop",
    StopReason.INTERRUPTED: "interrupted (Ctrl-C)",
}


# Input checks shared by the model classes (volumes, motion laws) and the scenario. Each
# raises the given error class (``DrakeRelaxError`` by default) with a one-line message
# that starts with ``what``, the key at fault.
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
    import numpy as np  # here, not above: the command's --help imports this module

    try:
        v = np.asarray(v, float).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{what}: expected 3 finite numbers") from None
    if v.size != 3 or not np.all(np.isfinite(v)):
        raise error(f"{what}: expected 3 finite numbers")
    return v


def unit(v, what, error=DrakeRelaxError):
    """``v`` normalised, if it is a finite non-zero vector."""
    import numpy as np

    v = np.asarray(v, float)
    norm = np.linalg.norm(v)
    if not np.isfinite(norm) or norm < 1e-12:
        raise error(f"{what}: must be a non-zero vector")
    return v / norm
