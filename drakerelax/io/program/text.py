"""Names written into robot programs, made harmless.

A scenario, joint or segment name reaches an exporter from files a user may have edited.
Loaders refuse line breaks and control characters in names, and so does the result
reader; the exporters escape anyway, so no name can end a comment and start a statement
on a controller (URScript runs every top-level line when the program loads) or add keys
to a YAML message.
"""


def comment_text(text):
    """``text`` as printable ASCII for a ``#`` comment: anything else (a line break, a
    control character, a Unicode line separator, any non-ASCII) as ``\\uXXXX``."""
    return "".join(c if " " <= c <= "~" else f"\\u{ord(c):04x}" for c in str(text))
