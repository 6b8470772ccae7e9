"""Bounds on the work one input may ask for, and on what one message may quote.

Any file within these bounds loads in well under a second and evaluates in time
proportional to its size; past them the loader stops with a one-line error naming the
key and the limit, before it allocates anything in proportion to the request.
"""

#: Scenario files larger than this are refused before they are parsed (bytes).
MAX_SCENARIO_BYTES = 10 * 1024 * 1024
#: Model files (URDF/SDF) larger than this are refused before they are parsed (bytes).
MAX_MODEL_BYTES = 50 * 1024 * 1024
#: YAML nodes visited while the document is read into the schema, aliases expanded:
#: an alias bomb stops here instead of growing without bound.
MAX_YAML_NODES = 1_000_000
#: Via-volumes of a path, shorthands expanded (checked before a shorthand is expanded).
MAX_VOLUMES = 10_000
#: Samples of one trajectory: sample_rate_hz × duration.
MAX_SAMPLES = 1_000_000
#: Node values of a spline motion law (trapezoidal.nodes, nodes.values, the law search).
MAX_LAW_NODES = 1_000
#: Magnitude of any number read from a scenario or model file (m, s, rad, degrees, ...):
#: far beyond any physical set-up, well within float arithmetic without overflow.
MAX_MAGNITUDE = 1e9
#: Magnitude of any integer setting (evaluations, seeds, counts).
MAX_INTEGER = 2**53
#: Joint velocity, acceleration and jerk limits below this are refused: they make every
#: motion infinitely slow (and the speed envelope infinite).
MIN_JOINT_LIMIT = 1e-6
#: Motion laws shorter than this (s) are refused: their derivatives scale as 1/T³.
MIN_DURATION_S = 1e-6
#: A value quoted in a message is cut to this many characters.
MAX_QUOTED = 100
#: A whole message is cut to this many characters.
MAX_MESSAGE = 500


def quote(value, limit=MAX_QUOTED):
    """``repr(value)`` on one line, cut to about ``limit`` characters."""
    try:
        text = repr(value)
    except Exception:  # a value whose repr fails still gets a message
        text = f"<{type(value).__name__}>"
    return one_line(text, limit)


def one_line(text, limit=MAX_MESSAGE):
    """``text`` with every line break shown as ``⏎`` and cut to ``limit`` characters."""
    text = str(text).replace("\r\n", "⏎").replace("\n", "⏎").replace("\r", "⏎")
    text = "".join(c if c.isprintable() else f"\\x{ord(c):02x}" for c in text)
    return text if len(text) <= limit else text[: limit - 1] + "…"
