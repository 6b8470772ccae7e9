"""The errors drakerelax raises for bad input.

Every message is one line that names the key, frame or via-point at fault and says
what is wrong, so the command line can print it as it is (exit code 2).
"""


class DrakeRelaxError(ValueError):
    """Base class: bad input the user can fix."""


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
