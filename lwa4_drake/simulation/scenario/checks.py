"""Range checks of a loaded scenario: the first problem is one ScenarioError line that
names the file and the dotted key."""

from __future__ import annotations

import math
from enum import Enum
from typing import NoReturn

from lwa4_drake.common.errors import ScenarioError, shown

#: Bounds that keep a run finite in time and memory, whatever a file asks for.
MAX_DURATION_S = 3600.0


class RangeCheck:
    """The checks of one source file; each raises ScenarioError on the first problem."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, message: str) -> NoReturn:
        raise ScenarioError(f"{self.source}: {key}: {message}")

    def finite(self, key: str, value: float) -> None:
        if not math.isfinite(value):
            self.fail(key, f"must be finite, got {value}")

    def positive(self, key: str, value: float) -> None:
        self.finite(key, value)
        if value <= 0:
            self.fail(key, f"must be > 0, got {value}")

    def non_negative(self, key: str, value: float) -> None:
        self.finite(key, value)
        if value < 0:
            self.fail(key, f"must be >= 0, got {value}")

    def time(self, key: str, value: float) -> None:
        """A time within the run's bound (s), >= 0."""
        self.non_negative(key, value)
        if value > MAX_DURATION_S:
            self.fail(key, f"must be <= {MAX_DURATION_S:g} s, got {value}")

    def choice(self, key: str, value: str, enum: type[Enum]) -> None:
        options = [m.value for m in enum]
        if value not in options:
            self.fail(key, f"must be one of {', '.join(options)}, got {shown(value)}")

    def vector(self, key: str, values: list[float], size: int) -> None:
        if len(values) != size:
            self.fail(key, f"must have {size} entries, got {len(values)}")
        for i, v in enumerate(values):
            self.finite(f"{key}[{i}]", v)

    def distinct(self, key: str, values: list, allowed, message: str,
                 may_be_empty: bool = False) -> None:
        """A list of distinct members of `allowed` (not empty unless `may_be_empty`)."""
        if (not values and not may_be_empty) or any(v not in allowed for v in values) \
                or len(set(values)) != len(values):
            self.fail(key, message)
