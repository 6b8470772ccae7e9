"""The motion law of a scenario, and the bound on the samples it makes at the scenario's
rate."""

from drakerelax.errors import DrakeRelaxError, ScenarioError
from drakerelax.limits import MAX_SAMPLES
from drakerelax.motion import MOTION_LAW_TYPES
from drakerelax.scenario.build_volumes import one_of


def build_motion_law(spec):
    kind, values = one_of(spec.motion_law, "motion_law")
    try:
        # An s_curve law comes unbound: the evaluator gives it the nominal path length.
        return MOTION_LAW_TYPES[kind].from_spec(values)
    except DrakeRelaxError as error:
        raise ScenarioError(str(error)) from None


def check_samples(duration, sample_rate_hz):
    """Raise ScenarioError when one trajectory would have more than MAX_SAMPLES samples."""
    samples = duration * sample_rate_hz
    if not samples <= MAX_SAMPLES:
        raise ScenarioError(
            f"sample_rate_hz: {sample_rate_hz:g} Hz × {duration:g} s = {samples:.4g} samples "
            f"per trajectory; at most {MAX_SAMPLES:,} are allowed"
        )
