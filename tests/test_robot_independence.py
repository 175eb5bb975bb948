"""Another arm: nothing in the package depends on the LWA4's numbers or names except the LWA4's
own files and the paper's reproduction. The numbers are read from the LWA4's URDF and its
DH table (not restated here), and searched for in every other module."""

from __future__ import annotations

import re
from pathlib import Path
from xml.etree import ElementTree

import lwa4_drake
from lwa4_drake.robot.dh import DH_TABLE, TOOL_OFFSET_M
from lwa4_drake.robot.lwa4 import urdf_path

PACKAGE = Path(lwa4_drake.__file__).parent
#: The LWA4's own modules, the paper's reproduction, and the public face that re-exports
#: the LWA4 module's names.
ALLOWED = {"robot/lwa4.py", "robot/dh.py", "__init__.py"}
REPRODUCTION = "studies/reproduction/"
#: The LWA4 module's names that say "the LWA4" (NUM_JOINTS: seven joints are allowed).
LWA4_SYMBOLS = ("arm_plant", "default_joint_limits", "TOOL_FRAME", "BODY_NAMES",
                "JOINT_NAMES", "PAPER_LINK_BODY", "Q0_DEG", "add_lwa4",
                "tool_point_in_last_body")


def lwa4_numbers() -> set[str]:
    """The URDF's limits and the DH lengths, as written, of three significant digits or more
    (0.3 or 15 would match any other quantity)."""
    root = ElementTree.parse(urdf_path()).getroot()
    written = {value.lstrip("-") for limit in root.iter("limit") for value in limit.attrib.values()}
    written |= {repr(d) for d, _, _ in DH_TABLE} | {repr(TOOL_OFFSET_M)}
    return {n for n in written if len(n.replace(".", "").strip("0")) >= 3}


def lwa4_pattern() -> re.Pattern:
    numbers = "|".join(re.escape(n) for n in sorted(lwa4_numbers()))
    names = "|".join(LWA4_SYMBOLS)
    return re.compile(rf"(?<![\w.])({numbers})(?![\w.])|\barm_\d_(link|joint)\b|\blwa4_tool\b"
                      rf"|\b({names})\b")


def test_the_searched_numbers_are_the_lwa4s():
    found = lwa4_numbers()
    assert {"0.436", "0.419", "1.257", "216", "81.5", "3.12", "0.328", "0.0824"} <= found
    assert "0.3" not in found and "15" not in found  # too short to be the LWA4's alone


def test_no_module_but_the_lwa4s_own_uses_its_numbers_or_names():
    pattern = lwa4_pattern()
    hits = []
    for path in sorted(PACKAGE.rglob("*.py")):
        where = path.relative_to(PACKAGE).as_posix()
        if where in ALLOWED or where.startswith(REPRODUCTION):
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if pattern.search(line.split("#")[0]):
                hits.append(f"{where}:{number}: {line.strip()}")
    assert not hits, "\n".join(hits)


def test_the_search_finds_what_it_looks_for():
    pattern = lwa4_pattern()
    for line in ("speed = 0.436", "frame = 'lwa4_tool'", "body = 'arm_3_link'",
                 "plant = arm_plant()", "limit = -2.16"):
        assert pattern.search(line), line
    for line in ("payload = 0.3", "speed = 0.4360", "x = 10.436", "arm_10_linkage = 1"):
        assert not pattern.search(line), line
