"""User errors: the exception for them, and the helpers that keep their message one line."""

from __future__ import annotations


class ScenarioError(ValueError):
    """A scenario file, override or output folder that cannot be used; one-line message."""


def one_line(text: str) -> str:
    """`text` on one line: each run of whitespace becomes a space, other control
    characters are shown escaped."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in " ".join(str(text).split()))


def shown(value, limit: int = 60) -> str:
    """`repr(value)`, cut to `limit` characters, for a one-line message."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit - 3]}..."
