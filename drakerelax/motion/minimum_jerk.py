"""The minimum-jerk law: the quintic polynomial, at rest with zero acceleration at both
ends."""

from dataclasses import dataclass

import numpy as np

from drakerelax.motion.base import MotionLaw, check_duration


@dataclass
class MinimumJerkSpec:
    """``motion_law.minimum_jerk``: duration (s)."""

    duration: float = 0.0


class MinimumJerk(MotionLaw):
    """The quintic s = 10τ³ − 15τ⁴ + 6τ⁵, τ = t/T: at rest with zero acceleration at
    both ends."""

    kind = "minimum_jerk"
    Spec = MinimumJerkSpec

    def __init__(self, duration):
        self.duration = check_duration(duration, "motion_law.minimum_jerk")

    def _evaluate(self, t):
        T = self.duration
        tau = t / T
        return np.vstack(
            [
                tau**3 * (10 - 15 * tau + 6 * tau**2),
                30 * tau**2 * (1 - tau) ** 2 / T,
                60 * tau * (1 - 3 * tau + 2 * tau**2) / T**2,
                60 * (1 - 6 * tau + 6 * tau**2) / T**3,
            ]
        )
