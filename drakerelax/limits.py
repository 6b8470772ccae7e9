"""Bounds on the work one input may ask for, and on what one message may quote.

Any file within these bounds loads in well under a second and evaluates in time
proportional to its size; past them the loader stops with a one-line error naming the
key and the limit, before it allocates anything in proportion to the request.
"""

import re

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


#: The parts of a message that a cut keeps whole: the leading key (``robot.model:``),
#: quoted names, and paths and URLs (a word with a slash).
_WHOLE = re.compile(r"^[\w.\[\]-]+:|'[^'\s][^']*'|\"[^\"]*\"|[^\s'\"]*[/\\][^\s'\"]*")
_ELLIPSIS = "…"


def quote(value, limit=MAX_QUOTED):
    """``repr(value)`` on one line, cut in the middle to at most ``limit`` characters (a
    long path keeps its beginning and its file name)."""
    try:
        text = repr(value)
    except Exception:  # a value whose repr fails still gets a message
        text = f"<{type(value).__name__}>"
    return _cut_middle(_flat(text), limit)


def one_line(text, limit=MAX_MESSAGE):
    """``text`` with every line break shown as ``⏎``, at most ``limit`` characters.

    A message that must be cut keeps what fixes the problem: the leading key, the quoted
    names and the paths stay whole, and the middles of the other stretches go first,
    longest first; only when those are not enough are the kept parts cut in their middles
    (a path keeps its beginning and its file name).
    """
    text = _flat(text)
    if len(text) <= limit:
        return text
    pieces, at = [], 0
    for match in _WHOLE.finditer(text):
        pieces += [[text[at : match.start()], False], [match.group(), True]]
        at = match.end()
    pieces.append([text[at:], False])
    excess = len(text) - limit
    for kept in (False, True):  # the other stretches first; then the kept ones, if need be
        cut = set()
        while excess > 0:
            open_ = [k for k, p in enumerate(pieces) if p[1] == kept and k not in cut]
            open_ = [k for k in open_ if len(pieces[k][0]) > 2]
            if not open_:
                break
            k = max(open_, key=lambda k: len(pieces[k][0]))
            piece = pieces[k][0]
            removed = min(excess + 1, len(piece) - 2)  # a character either side stays
            pieces[k][0] = _cut_middle(piece, len(piece) - removed + 1)
            cut.add(k)  # one cut per stretch
            excess -= removed - 1
    return _cut_middle("".join(p[0] for p in pieces), limit)


def _flat(text):
    text = str(text).replace("\r\n", "⏎").replace("\n", "⏎").replace("\r", "⏎")
    return "".join(c if c.isprintable() else f"\\x{ord(c):02x}" for c in text)


def _cut_middle(text, limit):
    """``text`` cut to ``limit`` characters by replacing its middle with an ellipsis."""
    if len(text) <= limit:
        return text
    if limit < 3:
        return text[:limit]
    keep = limit - 1
    head = keep - keep // 2
    return text[:head] + _ELLIPSIS + text[len(text) - keep // 2 :]
