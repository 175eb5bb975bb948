"""User errors: the exception for them, and the helpers that keep their message one line."""

from __future__ import annotations

import reprlib


class ScenarioError(ValueError):
    """A scenario file, override or output folder that cannot be used; one-line message."""


def one_line(text: str) -> str:
    """`text` on one line: each run of whitespace becomes a space, other control
    characters are shown escaped."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in " ".join(str(text).split()))


_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxlist, _SHORT.maxdict, _SHORT.maxstring = 1, 4, 4, 40


def shown(value) -> str:
    """A short repr of `value` for a message: nested, long or self-referring values (a
    YAML alias bomb) are cut without being walked whole."""
    return _SHORT.repr(value)


def is_interrupt(error: BaseException) -> bool:
    """Whether `error` is Ctrl-C, or was raised because of it: numba-compiled code hit by
    the signal returns a SystemError whose cause is the KeyboardInterrupt."""
    seen = set()
    while error is not None and id(error) not in seen:
        if isinstance(error, KeyboardInterrupt):
            return True
        seen.add(id(error))
        error = error.__cause__ or error.__context__
    return False
