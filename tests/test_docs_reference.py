"""The scenario reference is generated from the schema: every key is in it, with a type, a
default and a meaning, and its bounds are the range checks' (docs/reference/scenario.md)."""

from __future__ import annotations

import dataclasses
import re
import sys
import typing
from pathlib import Path

import pytest

from lwa4_drake.simulation.scenario import Scenario
from lwa4_drake.simulation.scenario.reference import (
    checked_keys,
    field_comments,
    scenario_reference,
)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs" / "_ext"))
from scenario_reference import leaf_systems, reference_markdown  # noqa: E402


def schema_keys(cls: type = Scenario, prefix: str = "") -> set[str]:
    """Every key a scenario file can hold, walked here apart from the generator."""
    keys = set()
    for f in dataclasses.fields(cls):
        key = prefix + f.name
        member = typing.get_args(f.type)[0] if typing.get_origin(f.type) is list else None
        if dataclasses.is_dataclass(f.type):
            keys |= schema_keys(f.type, key + ".")
            continue
        if member is not None and dataclasses.is_dataclass(member):
            keys |= schema_keys(member, key + "[].")
        keys.add(key)
    return keys


def documented() -> dict:
    return {k.key: k for section in scenario_reference() for k in section.keys}


def test_every_schema_key_is_in_the_reference_with_a_type_a_default_and_a_meaning():
    docs = documented()
    assert set(docs) == schema_keys()
    assert len(docs) > 100
    for key, doc in docs.items():
        assert doc.type and doc.default, key
        assert doc.meaning, f"{key}: no meaning; write a #: comment above the field"


def test_the_generated_page_has_a_row_for_every_key():
    rows = {line.split("|")[1].strip().strip("`") for line in reference_markdown().splitlines()
            if line.startswith("| `")}
    assert rows == schema_keys()


def test_the_checks_name_only_keys_of_the_schema():
    sections = {s.key for s in scenario_reference()}
    assert checked_keys() <= schema_keys() | sections


@pytest.mark.parametrize(("key", "bound"), [
    ("safety.k0", "> 0"),
    ("control.gains.kp", "> 0"),                       # a key built in a loop over names
    ("station.start_timeout", "must be <= 600 s"),     # a module constant filled in
    ("obstacles[].radius", "≥ 0"),                     # a list's member
    ("perception.face.noise", "must be <= 0.1 m"),     # a helper given its section
    ("safety.speed_target", "must be in (0, 1]"),
    ("avoidance.objective", "one of exponential, reciprocal, distance_sum, distance_squared"),
    ("trajectory.time_scaling", "the safety filter scales the path: it needs safety.enabled: true"),
])
def test_the_bounds_are_read_from_the_range_checks(key, bound):
    bounds = documented()[key].bounds
    assert bound in [b.text for b in bounds], bounds
    assert all(re.fullmatch(r"\w+\.py: _?check_\w+", b.where) for b in bounds), bounds


@dataclasses.dataclass
class _Example:
    #: The first line
    #: and the second.
    documented: float = 1.0
    undocumented: int = 0
    # a plain comment is not a meaning
    commented: str = ""


def test_a_meaning_is_the_attribute_comment_right_above_a_field():
    assert field_comments(_Example) == {"documented": "The first line and the second.",
                                        "undocumented": "", "commented": ""}


def test_the_api_reference_lists_the_blocks():
    blocks = leaf_systems()
    assert "lwa4_drake.control.safety.system.SafetyFilter" in blocks
    assert "lwa4_drake.person.motion_source.PersonMotion" in blocks
    assert len(blocks) >= 10
