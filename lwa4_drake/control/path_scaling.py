"""Path-speed scaling: the task as a path p(s) whose speed the safety filter may change.

The tip's straight line (and, for the serving task, the way back along it) becomes a path
p(s), s ∈ [0, s_end], with p′(s) = ±û and p″(s) = 0 (s_end = L, or 2L with the return).
The path state (s, ṡ) is discrete state of the PathScaling block; its outputs come from
that state and the time only, so the loop through the filter has no algebraic cycle. At
each control tick the filter chooses s̈ = s̈_nom + δs (control/safety/kernels.py, with
task consistency J Δq̈ = p′(s) δs), and the block integrates it over the tick the hold
keeps its torque:

    s⁺ = s + ṡ h + ½ s̈ h²,    ṡ⁺ = ṡ + s̈ h,

and [x_d, ẋ_d, ẍ_d] = [p(s), p′(s) ṡ, p′(s) s̈_nom + p″(s) ṡ²] (SPEC §10).

The nominal schedule is the scenario's trapezoid. While the filter has never changed the
path acceleration the block plays the trapezoid's exact piecewise polynomial, so a run in
which nothing intervenes is bit for bit the run without scaling. From the first change on,
the trapezoid is state feedback towards the leg's goal g: +a up to the peak speed, then
the braking −ṡ²/(2(g − s)) that stops exactly at g; after a stop or a back-off it resumes
within the nominal acceleration. A speed cap along the way out (a posture plan's,
simulation/posture_plan.py, or a spoon's slow approach to the mouth, SpeedCap.approach)
makes the schedule this feedback from the start, with the peak speed lowered to the cap's
braking curve. The spoon waits `return_after` at the far end after it
last arrived there, then comes back. Once the person has taken the bite (input
`bite_taken`, when the block has one: person/bite_transfer.py), it comes back at once, from
wherever it gave way to: s jumps to the way back's arc length of the same point, 2L − s,
with ṡ → −ṡ, so the tip's position and velocity stay continuous; on the way back the path
never again heads for the face (s stays ≥ L). The filter's path row knows the floor s ≥ 0
only: a back-off it asks for on the way back stops at L here, a tick's difference between
what it planned and what the path does.

A protective stop (input `protective_stop`, when the block has a stop deceleration: a stale
view of the scene, perception/observer.py) brakes the path to standstill at that deceleration
and holds it there (ISO 10218-1's category 2: a controlled stop, the drives
powered, standstill kept); once the input clears, the feedback above resumes towards the
leg's goal.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.trajectories import PiecewisePolynomial

from lwa4_drake.common.caching import declare_result_cache
from lwa4_drake.control.trajectory import TrapezoidalProfile, trapezoidal_line

#: path_state port: [s, ṡ, s̈_nom, s_end, p′(s) (3), the nominal schedule's s at t].
PATH_STATE_SIZE = 8
#: Where the nominal schedule's s sits in it.
SCHEDULED_S_INDEX = 7
#: Arc length (m) within which the path counts as arrived at a goal.
ARRIVAL_TOLERANCE_M = 1e-9
#: Steps of an approach's linear slow-down (SpeedCap.approach).
APPROACH_SEGMENTS = 10


def segment(arc: Sequence[float], s: float) -> int:
    """k with arc[k] <= s < arc[k+1] on a grid of two or more arc lengths, an array or a list
    (the first or last segment outside it)."""
    # (bisect and plain ints: np.searchsorted and np.clip on a scalar cost microseconds, and
    # the path block asks each tick)
    return min(max(bisect.bisect_right(arc, s) - 1, 0), len(arc) - 2)


@dataclass(frozen=True)
class SpeedCap:
    """ṡ <= cap[k] on the segment [arc[k], arc[k+1]] of the way out (a posture plan's,
    simulation/posture_plan.py); past arc[-1] only the peak speed holds."""

    arc: np.ndarray
    cap: np.ndarray

    @classmethod
    def approach(cls, length: float, peak_speed: float, speed: float, distance: float,
                 segments: int = APPROACH_SEGMENTS) -> SpeedCap:
        """The last `distance` (m) of a way out of `length` at a speed falling linearly from
        `peak_speed` to `speed` (m/s), in `segments` steps: a spoon slowing as it nears the
        mouth (SPEC §11)."""
        start = max(length - distance, 0.0)
        arc = np.concatenate([[0.0], np.linspace(start, length, segments + 1)])
        fraction = np.arange(1, segments + 1) / segments
        cap = np.concatenate([[peak_speed], peak_speed + (speed - peak_speed) * fraction])
        if start == 0.0:  # the whole way out is the approach
            arc, cap = arc[1:], cap[1:]
        return cls(arc, np.minimum(cap, peak_speed))

    def speeds(self, peak_speed: float, acceleration: float, length: float) -> np.ndarray:
        """At each node, the fastest ṡ within the caps of its segments and the peak speed
        from which every cap ahead, and a stop at `length`, is reached within
        `acceleration` (a backward pass)."""
        node = np.full(self.arc.size, peak_speed)
        node[:-1] = np.minimum(node[:-1], self.cap)
        node[1:] = np.minimum(node[1:], self.cap)
        if self.arc[-1] >= length - ARRIVAL_TOLERANCE_M:
            node[-1] = 0.0
        for k in range(self.arc.size - 2, -1, -1):
            node[k] = min(node[k], math.sqrt(node[k + 1] ** 2 + 2.0 * acceleration
                                             * (self.arc[k + 1] - self.arc[k])))
        return node


@dataclass(frozen=True)
class ScaledPath:
    """The straight path from `start` along `displacement`, and back after `return_after`
    (s) if given, under the trapezoid (peak speed, acceleration, start time)."""

    start: np.ndarray
    displacement: np.ndarray
    peak_speed: float
    acceleration: float
    start_time: float = 0.0
    return_after: float | None = None
    #: A cap on ṡ along the way out (the way back keeps the peak speed); the schedule is
    #: then state feedback from the start.
    speed_cap: SpeedCap | None = None

    @cached_property
    def _cap_speeds(self) -> np.ndarray:
        return self.speed_cap.speeds(self.peak_speed, self.acceleration, self.length)

    @cached_property
    def _cap_lists(self) -> tuple[list[float], list[float], list[float]]:
        """The cap's arc, caps and node speeds as Python floats (asked for every tick)."""
        cap = self.speed_cap
        return cap.arc.tolist(), cap.cap.tolist(), self._cap_speeds.tolist()

    def allowed_speed(self, s: float) -> float:
        """The peak speed, or within a speed cap the node speeds' braking curve at s."""
        if self.speed_cap is None:
            return self.peak_speed
        arc, caps, speeds = self._cap_lists
        if s >= arc[-1]:
            return self.peak_speed
        k = segment(arc, s)
        ahead = speeds[k + 1]
        return min(caps[k], self.peak_speed,
                   math.sqrt(ahead * ahead + 2.0 * self.acceleration * (arc[k + 1] - s)))

    # (cached: the path block asks for these every control tick)
    @cached_property
    def length(self) -> float:
        return float(np.linalg.norm(self.displacement))

    @cached_property
    def direction(self) -> np.ndarray:
        return self.displacement / self.length if self.length > 0 else np.zeros(3)

    @cached_property
    def end(self) -> float:
        """s_end: L, or 2L with the way back."""
        return self.length * (1.0 if self.return_after is None else 2.0)

    @cached_property
    def nominal_arrival(self) -> float:
        """When the trapezoid reaches the far end (s)."""
        return self.start_time + self._outbound.duration

    @cached_property
    def nominal_return(self) -> float:
        """When the trapezoid starts back (s; inf without a return)."""
        return math.inf if self.return_after is None else self.nominal_arrival + self.return_after

    def polynomial(self) -> PiecewisePolynomial:
        """The nominal trapezoid's [x_d, ẋ_d, ẍ_d] as the exact piecewise polynomial that a
        TrajectorySource plays (control/trajectory.py)."""
        return trapezoidal_line(self.start, self.displacement, self.peak_speed,
                                self.acceleration, self.start_time, self.return_after)

    @cached_property
    def _outbound(self) -> TrapezoidalProfile:
        return TrapezoidalProfile(self.length, self.peak_speed, self.acceleration,
                                  self.start_time)

    @cached_property
    def _inbound(self) -> TrapezoidalProfile:
        return TrapezoidalProfile(self.length, self.peak_speed, self.acceleration,
                                  self.nominal_return)

    def scheduled(self, t: float) -> tuple[float, float]:
        """(s, ṡ) of the nominal trapezoid at t."""
        if t < self.nominal_return:
            s, s_dot, _ = self._outbound(t)
            return s, s_dot
        s, s_dot, _ = self._inbound(t)
        return self.length + s, s_dot

    def tangent(self, s: float, t: float, return_time: float) -> np.ndarray:
        """p′(s): along the line on the way out and while waiting at the far end (where the
        path may still back off), against it once the way back has begun."""
        return self.direction * self.heading(s, t, return_time)

    def heading(self, s: float, t: float, return_time: float) -> float:
        """1 where p′(s) is along the line, −1 where against it (tangent)."""
        back = s > self.length or self.goal(s, t, return_time) > self.length
        return -1.0 if back else 1.0

    @cached_property
    def unit(self) -> tuple[float, float, float]:
        """û as Python floats (the path block's outputs are built from them every tick)."""
        return tuple(self.direction.tolist())

    @cached_property
    def _start(self) -> tuple[float, float, float]:
        return tuple(np.asarray(self.start, dtype=float).tolist())

    def motion(self, s: float, s_dot: float, s_ddot: float, heading: float) -> np.ndarray:
        """[p(s), p′(s) ṡ, p′(s) s̈] of the line (p″ = 0), p′ = heading · û."""
        (x, y, z), (ux, uy, uz) = self._start, self.unit
        k = self.length - abs(self.length - s)
        tx, ty, tz = heading * ux, heading * uy, heading * uz
        return np.array((x + k * ux, y + k * uy, z + k * uz, tx * s_dot, ty * s_dot, tz * s_dot,
                         tx * s_ddot, ty * s_ddot, tz * s_ddot))

    def point(self, s: float) -> np.ndarray:
        """p(s)."""
        return self.motion(s, 0.0, 0.0, 1.0)[:3]

    def goal(self, s: float, t: float, return_time: float) -> float:
        """The arc length the schedule heads for at (s, t): the far end, then, once it has
        waited there until `return_time` (or is on the way back), the start again."""
        L = self.length
        if self.return_after is None or (s <= L and (s < L - ARRIVAL_TOLERANCE_M
                                                     or t < return_time)):
            return L
        return 2.0 * L

    def nominal_acceleration(self, s: float, s_dot: float, t: float, return_time: float,
                             period: float) -> float:
        """s̈_nom: the trapezoid as state feedback towards the current goal."""
        if t < self.start_time or self.length == 0.0:
            return -s_dot / period
        a = self.acceleration
        remaining = self.goal(s, t, return_time) - s
        if remaining <= ARRIVAL_TOLERANCE_M:
            return -s_dot / period
        if s_dot > 0.0 and s_dot * s_dot / (2.0 * remaining) >= a:
            return -s_dot * s_dot / (2.0 * remaining)
        v = self.allowed_speed(s + max(s_dot, 0.0) * period)
        # a cap's braking curve decelerates at a itself: tracking it tick by tick needs a
        # little more
        brake = a if self.speed_cap is None else 2.0 * a
        accelerate = min(a, (v - s_dot) / period) if s_dot < v else \
            max(-brake, (v - s_dot) / period)
        # never past the goal within the tick: the law feeds this forward, and the block
        # would clamp at the goal what the law had been told to expect
        return min(accelerate, 2.0 * (remaining - s_dot * period) / (period * period))


def stopping_acceleration(deceleration: float, s_dot: float, period: float) -> float:
    """s̈ of a protective stop: towards ṡ = 0 at `deceleration`, exactly there."""
    return -math.copysign(min(deceleration, abs(s_dot) / period), s_dot)


def path_state(path: ScaledPath, polynomial: PiecewisePolynomial, state: np.ndarray, t: float,
               period: float, stop_deceleration: float | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """([x_d, ẋ_d, ẍ_d], [s, ṡ, s̈_nom, s_end, p′(s), scheduled s]) at `state` and t: the
    trapezoid's own polynomial while on schedule, the state feedback once scaled, and the
    brake to standstill at `stop_deceleration` during a protective stop."""
    s, s_dot, mode, return_time = state
    if mode == 0.0:  # on schedule (a stop begins from it)
        s, s_dot = path.scheduled(t)
    if mode == 0.0 and stop_deceleration is None:
        heading = 1.0 if t < path.nominal_return else -1.0
        motion = np.concatenate([polynomial.EvalDerivative(t, k).ravel() for k in range(3)])
        s_ddot = float(motion[6:] @ (path.direction * heading))
    else:
        heading = path.heading(s, t, return_time)
        s_ddot = path.nominal_acceleration(s, s_dot, t, return_time, period) \
            if stop_deceleration is None else \
            stopping_acceleration(stop_deceleration, s_dot, period)
        motion = path.motion(s, s_dot, s_ddot, heading)
    ux, uy, uz = path.unit
    return motion, np.array((s, s_dot, s_ddot, path.end, heading * ux, heading * uy,
                             heading * uz, path.scheduled(t)[0]))


def homeward(path: ScaledPath, state: np.ndarray, s_ddot: float, t: float
             ) -> tuple[np.ndarray, float]:
    """The path state and its s̈ turned back at t (the bite taken): on the way back from
    the same point, at the same velocity and acceleration (s → 2L − s, ṡ → −ṡ, s̈ → −s̈),
    returning now. A path already on its way back is left as it is."""
    s, s_dot, mode, return_time = state
    if mode == 0.0:
        if t >= path.nominal_return:  # on schedule, and the schedule's way back has begun
            return state, s_ddot
        (s, s_dot), mode = path.scheduled(t), 1.0
    L = path.length
    if s < L:
        s, s_dot, s_ddot = 2.0 * L - s, -s_dot, -s_ddot
    return np.array([s, s_dot, mode, min(return_time, t)]), s_ddot


def advance(path: ScaledPath, state: np.ndarray, nominal_s_ddot: float, s_ddot: float,
            t: float, period: float, stopping: bool = False) -> np.ndarray:
    """The path state one tick on, under the s̈ the filter chose: on schedule until the first
    tick it differs from s̈_nom or a stop begins, then integrated; within [0, s_end], held at
    the far end until the return, and never back past it once returning."""
    s, s_dot, mode, return_time = state
    if mode == 0.0:
        if s_ddot == nominal_s_ddot and not stopping:
            return state.copy()
        (s, s_dot), mode = path.scheduled(t), 1.0
    s_next = s + s_dot * period + 0.5 * s_ddot * period * period
    s_dot_next = s_dot + s_ddot * period
    L = path.length
    far = path.goal(s, t, return_time) == L  # heading out (or waiting at the far end)
    if far and s < L - ARRIVAL_TOLERANCE_M <= s_next and path.return_after is not None:
        return_time = max(return_time, t + period + path.return_after)
    ceiling, floor = (L, 0.0) if far else (path.end, L)
    if s_next >= ceiling:
        s_next, s_dot_next = ceiling, 0.0
    if s_next <= floor:
        s_next, s_dot_next = floor, max(s_dot_next, 0.0)
    return np.array([s_next, s_dot_next, mode, return_time])


class PathScaling(LeafSystem):
    """The scaled path as a block: discrete state [s, ṡ, mode (0 on schedule, 1 scaled),
    the earliest return time], updated every control period from the input
    `path_acceleration` (the filter's s̈) and, with a `stop_deceleration` (m/s²),
    `protective_stop` (> 0.5: stop) and, with `returns_on_bite`, `bite_taken` (> 0.5: the
    way back now); outputs `desired_motion` [x_d, ẋ_d, ẍ_d] (9) and
    `path_state` [s, ṡ, s̈_nom, s_end, p′(s), the nominal schedule's s] (PATH_STATE_SIZE),
    from the state and the time only (no direct feedthrough), computed once a tick."""

    def __init__(self, path: ScaledPath, period: float,
                 stop_deceleration: float | None = None, returns_on_bite: bool = False) -> None:
        super().__init__()
        self.path = path
        polynomial = path.polynomial()
        mode = 0.0 if path.speed_cap is None else 1.0  # a capped schedule: feedback at once
        self.DeclareDiscreteState(BasicVector([0.0, 0.0, mode, path.nominal_return]))
        self.acceleration_port = self.DeclareVectorInputPort("path_acceleration", 1)
        stoppable = stop_deceleration is not None
        self.stop_port = self.DeclareVectorInputPort("protective_stop", 1) if stoppable \
            else None
        tickets = {self.xd_ticket(), self.time_ticket()}
        if stoppable:
            tickets.add(self.stop_port.ticket())

        self.bite_port = self.DeclareVectorInputPort("bite_taken", 1) if returns_on_bite \
            else None

        def stopping(context) -> bool:
            return stoppable and self.stop_port.Eval(context)[0] > 0.5

        def bite_taken(context) -> bool:
            return returns_on_bite and self.bite_port.Eval(context)[0] > 0.5

        outputs = declare_result_cache(
            self, "path_outputs", lambda context: path_state(
                path, polynomial, context.get_discrete_state_vector().value(),
                context.get_time(), period, stop_deceleration if stopping(context) else None),
            tickets)
        self.DeclareVectorOutputPort(
            "desired_motion", 9, lambda c, out: out.SetFromVector(outputs.Eval(c)[0]),
            prerequisites_of_calc={outputs.ticket()})
        self.DeclareVectorOutputPort(
            "path_state", PATH_STATE_SIZE, lambda c, out: out.SetFromVector(outputs.Eval(c)[1]),
            prerequisites_of_calc={outputs.ticket()})

        def update(context, discrete_state) -> None:
            nominal = outputs.Eval(context)[1][2]
            s_ddot = float(self.acceleration_port.Eval(context)[0])
            if not math.isfinite(s_ddot):
                s_ddot = nominal
            state, t = context.get_discrete_state_vector().value(), context.get_time()
            if bite_taken(context):
                state, s_ddot = homeward(path, state, s_ddot, t)
            discrete_state.set_value(advance(path, state, nominal, s_ddot, t, period,
                                             stopping(context)))

        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, update)
