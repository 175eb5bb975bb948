"""Desired task-space trajectory: a straight line with a trapezoidal speed profile.

The paper's benchmark (Section 6.2, Fig. 11) moves the tip along a straight
line with a trapezoidal velocity; a zero-length line is a constant hold
(Section 6.1). One output, "desired_motion" = [x_d, ẋ_d, ẍ_d] (9).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from pydrake.systems.framework import LeafSystem


@dataclass(frozen=True)
class TrapezoidalProfile:
    """Arc length s(t) from 0 to `length` with speed limit v and acceleration a.

    When the line is too short to reach v (length < v²/a) the profile is a
    triangle with peak speed sqrt(a·length).
    """

    length: float
    peak_speed: float
    acceleration: float
    start_time: float = 0.0

    @cached_property
    def reached_speed(self) -> float:
        return min(self.peak_speed, float(np.sqrt(self.acceleration * self.length)))

    @cached_property
    def ramp_time(self) -> float:
        return self.reached_speed / self.acceleration

    @cached_property
    def duration(self) -> float:
        if self.length == 0.0:
            return 0.0
        return 2.0 * self.ramp_time + (self.length - self.reached_speed * self.ramp_time) / self.reached_speed

    def __call__(self, t: float) -> tuple[float, float, float]:
        """(s, ṡ, s̈) at time t."""
        if self.length == 0.0:
            return 0.0, 0.0, 0.0
        tau = min(max(t - self.start_time, 0.0), self.duration)
        v, a, ramp, total = self.reached_speed, self.acceleration, self.ramp_time, self.duration
        if tau < ramp:
            return 0.5 * a * tau**2, a * tau, a if t >= self.start_time else 0.0
        if tau <= total - ramp:
            return 0.5 * a * ramp**2 + v * (tau - ramp), v, 0.0
        left = total - tau
        return self.length - 0.5 * a * left**2, a * left, -a if tau < total else 0.0


class LineTrajectory(LeafSystem):
    """x_d(t) = start + s(t) û along the segment start -> start + displacement."""

    def __init__(
        self,
        start: np.ndarray,
        displacement: np.ndarray,
        peak_speed: float,
        acceleration: float,
        start_time: float = 0.0,
    ) -> None:
        super().__init__()
        self.start = np.asarray(start, dtype=float)
        displacement = np.asarray(displacement, dtype=float)
        length = float(np.linalg.norm(displacement))
        self.direction = displacement / length if length > 0 else np.zeros(3)
        self.profile = TrapezoidalProfile(length, peak_speed, acceleration, start_time)
        self.DeclareVectorOutputPort("desired_motion", 9, self._motion,
                                     prerequisites_of_calc={self.time_ticket()})

    def motion(self, t: float) -> np.ndarray:
        """[x_d, ẋ_d, ẍ_d] at time t."""
        s, s_dot, s_ddot = self.profile(t)
        d = self.direction
        return np.concatenate((self.start + s * d, s_dot * d, s_ddot * d))

    def _motion(self, context, output) -> None:
        output.SetFromVector(self.motion(context.get_time()))
