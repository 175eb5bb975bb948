"""Desired task-space trajectory: a straight line with a trapezoidal speed profile (and back).

The paper's benchmark (Section 6.2, Fig. 11) moves the tip along a straight
line with a trapezoidal velocity; a zero-length line is a constant hold
(Section 6.1). The diagram plays it with Drake's C++ TrajectorySource over an
exact piecewise polynomial (trapezoidal_line), whose output is
[x_d, ẋ_d, ẍ_d] (9); TrapezoidalProfile is the profile itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from pydrake.polynomial import Polynomial
from pydrake.trajectories import PiecewisePolynomial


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


#: Drake's shortest trajectory segment is 1e-10 s; shorter pieces are left out.
MIN_SEGMENT_S = 1e-9


def trapezoidal_line(start: np.ndarray, displacement: np.ndarray, peak_speed: float,
                     acceleration: float, start_time: float = 0.0,
                     return_after: float | None = None) -> PiecewisePolynomial:
    """x_d(t) = start + s(t) û as an exact piecewise polynomial (quadratic, linear, quadratic)
    for Drake's C++ TrajectorySource: [x_d, ẋ_d, ẍ_d] with output_derivative_order=2.
    With `return_after` (s), the line is run back to `start` that long after it ends, with
    the same profile (the meal-serving task: bowl, mouth, wait, bowl).

    It agrees with TrapezoidalProfile to rounding at every time, and at the breaks
    too: the profile counts the cruise-end instant to the cruise (tau <= total −
    ramp) while a piecewise polynomial takes the segment that starts at a break, so
    the deceleration starts one ulp after the cruise ends. (With start_time > 0 the
    profile compares t − start_time with its breaks, this t itself: within an ulp of
    a break the two may pick neighbouring segments.) Constant segments hold the
    start before start_time and the end after the motion, with zero derivatives.
    A segment shorter than MIN_SEGMENT_S (a triangle profile's cruise) gives way to
    the one after it, so at a triangle's peak instant the two may differ as well.
    """
    start = np.asarray(start, dtype=float)
    displacement = np.asarray(displacement, dtype=float)
    if not np.linalg.norm(displacement) > 0:
        return PiecewisePolynomial(start.reshape(3, 1))  # a hold
    pieces, end = _leg(start, displacement, peak_speed, acceleration, start_time)
    if return_after is not None:
        back, end = _leg(start + displacement, -displacement, peak_speed, acceleration,
                         end + return_after)
        pieces += back[1:]  # the first leg's final hold lasts until the way back starts
    kept = [pieces[0]]
    for begin, piece in pieces[1:]:  # Drake needs every segment longer than MIN_SEGMENT_S
        if begin - kept[-1][0] < MIN_SEGMENT_S:
            kept.pop()
        kept.append((begin, piece))
    return PiecewisePolynomial([piece for _, piece in kept],
                               [begin for begin, _ in kept] + [end + 1e9])


def _leg(start: np.ndarray, displacement: np.ndarray, peak_speed: float, acceleration: float,
         t0: float) -> tuple[list[tuple[float, np.ndarray]], float]:
    """The (begin time, polynomial) pieces of one straight leg starting at t0 — a hold of
    `start`, the ramp, the cruise, the ramp down, a hold of the end — and its end time."""
    length = float(np.linalg.norm(displacement))
    u = displacement / length
    profile = TrapezoidalProfile(length, peak_speed, acceleration, t0)
    a, v, ramp = profile.acceleration, profile.reached_speed, profile.ramp_time
    end = t0 + profile.duration

    def segment(coefficients: tuple[float, ...]) -> np.ndarray:
        """x_i(τ) = start_i + u_i Σ c_k τ^k."""
        return np.array([[Polynomial([start[i] + u[i] * coefficients[0],
                                      *(u[i] * c for c in coefficients[1:])])] for i in range(3)])

    cruise_end = np.nextafter(end - ramp, np.inf)  # "<=": the instant end − ramp cruises
    return [(min(0.0, t0) - 1.0, segment((0.0,))),
            (t0, segment((0.0, 0.0, 0.5 * a))),
            (t0 + ramp, segment((0.5 * a * ramp**2, v))),
            (cruise_end, segment((length - 0.5 * a * ramp**2, a * ramp, -0.5 * a))),
            (end, segment((length,)))], end


def desired_motion(path: PiecewisePolynomial, t: float) -> np.ndarray:
    """[x_d, ẋ_d, ẍ_d] at t, as the TrajectorySource outputs it."""
    return np.concatenate([path.EvalDerivative(t, k).ravel() for k in range(3)])
