"""The one rule by which a name becomes a file or folder name.

A safe name is 1 to 64 characters from A-Z, a-z, 0-9, '.', '_', '-' and '+',
not starting with '.': no separator, no control character, never '.' or '..', no
hidden file (the temporary folders beside a run start with '.', so no name can
collide with one). Names from a scenario (its own, its obstacles') must be safe
as they are and are never rewritten, so two names never share a folder; labels
made by the code (figure titles) are turned into safe names by `slug`; the
code's own names (sweep members, campaign scenes and methods) follow the rule.
"""

from __future__ import annotations

import re

from lwa4_drake.common.errors import ScenarioError, shown

MAX_NAME_LENGTH = 64
SAFE_NAME = re.compile(r"[A-Za-z0-9_+-][A-Za-z0-9._+-]*")
RULE = (f"1-{MAX_NAME_LENGTH} characters from letters, digits, '.', '_', '-', '+', "
        "not starting with '.'")


def is_safe_name(name: str) -> bool:
    return len(name) <= MAX_NAME_LENGTH and SAFE_NAME.fullmatch(name) is not None


def checked_name(name: str, where: str) -> str:
    """`name` itself if it is safe as a file name; else ScenarioError naming `where`."""
    if not is_safe_name(name):
        raise ScenarioError(f"{where}: {shown(name)} is not a safe name ({RULE})")
    return name


def slug(label: str) -> str:
    """A label as a safe name: lowercase, each character other than an ASCII letter or
    digit becomes '_', trimmed of '_' at both ends, at most MAX_NAME_LENGTH long."""
    text = "".join(c if c.isascii() and c.isalnum() else "_" for c in label.lower())
    return checked_name(text.strip("_")[:MAX_NAME_LENGTH].rstrip("_"), f"label {label!r}")
