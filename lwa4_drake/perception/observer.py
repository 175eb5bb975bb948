"""The scene as a camera and a body tracker see it: a block between the truth and the control.

Every `1/rate` s a frame captures every tracked point — the two ends of each obstacle's
segment (a sphere's are its centre), in the truth's motion rows — with Gaussian noise of
`noise` (m) per coordinate; it is lost with probability `dropout` or within an `outage`
[start, end] (s), and otherwise arrives
`latency` s later. The noise and the losses of frame k come from the generator seeded
(seed, k): a run is reproducible, and its frames do not depend on when it is asked. Each
arriving frame corrects the tracks (perception/tracker.py). At every tick the block outputs
the tracks predicted to the present as motion rows [start, end, their velocities, zero
accelerations] (geometry/critical_points.py's layout), each pair's margin (the tracker's
error bound at the prediction's horizon τ; for an obstacle known to be static, the mean of
its frames and its σ/√k: perception/tracker.py), and `stale`: no frame has arrived for
longer than `stale_after` (or none yet), on which the path makes a protective stop
(control/path_scaling.py). The horizon of the margin
is held at `stale_after` + latency + 1/rate: past it the arm stands still, and a margin
that kept growing would push it away from a person it can no longer see. Below, it is held
at latency + 1/rate, its largest while the frames come: a margin that grew within each frame
and dropped at each arrival would move every clearance by that sawtooth at the frame rate
(some 10 mm at 30 Hz), which the barrier, blind to the margin's rate, answers as an obstacle
that jumps. Each moving obstacle has the tracker of its own acceleration bound (the Kalman
filter of that bound: a head's smooths more than a hand's), the bound its margin assumes.

The block reads the truth only when a frame is captured: the control sees nothing else
(tested by moving the truth after the last frame). Its outputs depend on its state and the
time only, so it adds no algebraic loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from lwa4_drake.common.caching import declare_result_cache
from lwa4_drake.geometry.critical_points import MOTION_SIZE
from lwa4_drake.perception.tracker import (
    TrackerDesign,
    alpha_beta_correct,
    static_correct,
    static_margin,
)

#: A tick's time within this of a capture or an arrival counts as at it (s).
TIME_TOLERANCE_S = 1e-9
#: Before its first frame a track sits this far away (m): no pair is near it.
UNSEEN_DISTANCE_M = 1e3
#: perception_log port: [stale, age of the newest frame (s), horizon τ (s), frames captured,
#: frames lost, the largest margin (m)]; its columns.
STALE, AGE, HORIZON, CAPTURED, LOST, LARGEST_MARGIN = range(6)
PERCEPTION_LOG_SIZE = 6
#: Coordinates tracked per obstacle: its segment's two ends.
POINT_COORDINATES = 6
#: The least acceleration (m/s²) a tracker is designed for: a part bounded by 0 (a thigh on
#: the seat) still gets a filter that follows, its margin the noise's alone.
MIN_DESIGN_ACCELERATION = 0.1


@dataclass(frozen=True)
class SensorSettings:
    """The camera and tracker of the scenario's `perception:` section (rates in Hz, times in
    s, lengths in m, accelerations in m/s²; `sigmas`: the margin's z)."""

    rate: float
    latency: float
    noise: float
    dropout: float
    stale_after: float
    max_acceleration: float
    sigmas: float
    seed: int
    outage: tuple[float, float] | None = None
    #: A second camera's own stream of noise and losses (0: the body camera's, (seed, k)).
    stream: int = 0


class ObservedScene(LeafSystem):
    """Input `true_motion` (m × 18, every obstacle's truth); outputs `estimated_motion`
    (m × 18), `pair_margin` (p), `stale` (1) and `perception_log` (PERCEPTION_LOG_SIZE).
    `static` (m,) marks obstacles known not to move, `pair_obstacle` (p,) each pair's
    obstacle; `accelerations` (m,) the acceleration each moving obstacle's margin assumes
    (m/s²; default the sensor's max_acceleration for all)."""

    def __init__(self, sensor: SensorSettings, static: np.ndarray, pair_obstacle: np.ndarray,
                 period: float, accelerations: np.ndarray | None = None) -> None:
        super().__init__()
        m, c = len(static), POINT_COORDINATES
        self.sensor, self.tracker = sensor, TrackerDesign.design(
            1.0 / sensor.rate, sensor.noise, sensor.max_acceleration)
        moving = ~np.asarray(static, dtype=bool)
        bounds = (np.full(m, sensor.max_acceleration) if accelerations is None
                  else np.asarray(accelerations, dtype=float).reshape(m))
        # each obstacle's tracker: the Kalman filter of its own bound (a static one's is unused)
        designs = {a: self.tracker if a == sensor.max_acceleration else TrackerDesign.design(
            1.0 / sensor.rate, sensor.noise, max(a, MIN_DESIGN_ACCELERATION))
            for a in np.unique(bounds[moving])}
        alpha = np.repeat([designs[a].alpha if a in designs else 0.0 for a in bounds], c)
        beta_rate = np.repeat([designs[a].beta / designs[a].period if a in designs else 0.0
                               for a in bounds], c)
        groups = [(designs[a], a, np.flatnonzero(moving & (bounds == a))) for a in designs]
        frame_horizon = sensor.latency + 1.0 / sensor.rate
        # each group's margin at the horizon held while the frames come, computed once
        at_frame_horizon = [design.margin(frame_horizon, sensor.sigmas, bound)
                            for design, bound, _ in groups]
        pair_obstacle = np.asarray(pair_obstacle, dtype=np.int64)
        slots = int(np.ceil(sensor.latency * sensor.rate)) + 2  # frames in flight, at most
        horizon_cap = sensor.stale_after + sensor.latency + 1.0 / sensor.rate
        # state: tracks [p (m·6), v (m·6)], [time of the last corrected frame's capture, time
        # of the last arrival, next frame index, frames lost, frames corrected], slots
        # [capture time, m·6]
        tracks, clock, slot = 2 * m * c, 5, 1 + m * c
        at_rest = np.repeat(np.asarray(static, dtype=bool), c)  # the coordinates known static
        initial = np.concatenate([np.zeros(tracks), [np.nan, np.nan, 0.0, 0.0, 0.0],
                                  np.tile(np.concatenate([[np.nan], np.zeros(m * c)]), slots)])
        self.DeclareDiscreteState(BasicVector(initial))
        self.true_motion_port = self.DeclareVectorInputPort("true_motion", m * MOTION_SIZE)

        def split(x):
            track = x[:tracks]
            return (track[:m * c], track[m * c:], x[tracks:tracks + clock],
                    x[tracks + clock:].reshape(slots, slot))

        def update(context, discrete_state) -> None:
            t = context.get_time()
            x = context.get_discrete_state_vector().value()
            _, _, times, queue = split(x)
            frame = int(times[2])
            if frame / sensor.rate > t + TIME_TOLERANCE_S and not (
                    queue[:, 0] + sensor.latency <= t + TIME_TOLERANCE_S).any():
                return  # no capture and no arrival at this tick: the state stays
            x = x.copy()
            position, velocity, times, queue = split(x)
            if frame / sensor.rate <= t + TIME_TOLERANCE_S:  # capture frame k
                generator = np.random.default_rng(
                    [sensor.seed, frame] + ([sensor.stream] if sensor.stream else []))
                lost = generator.random() < sensor.dropout or (
                    sensor.outage is not None and sensor.outage[0] <= t <= sensor.outage[1])
                measured = self.true_motion_port.Eval(context).reshape(m, MOTION_SIZE)[:, :c]
                measured = measured.ravel() + generator.normal(0.0, sensor.noise, m * c)
                if lost:
                    times[3] += 1
                else:
                    free = int(np.flatnonzero(np.isnan(queue[:, 0]))[0])
                    queue[free, 0], queue[free, 1:] = t, measured
                times[2] = frame + 1
            for i in np.argsort(queue[:, 0]):  # arrivals, oldest first (NaN sorts last)
                captured = queue[i, 0]
                if not captured + sensor.latency <= t + TIME_TOLERANCE_S:
                    break
                times[4] += 1
                if np.isnan(times[0]):  # a track starts at its first frame, at rest
                    position[:], velocity[:] = queue[i, 1:], 0.0
                else:
                    mean = static_correct(position[at_rest], times[4], queue[i, 1:][at_rest])
                    position[:], velocity[:] = alpha_beta_correct(
                        position, velocity, captured - times[0], queue[i, 1:], alpha, beta_rate)
                    position[at_rest], velocity[at_rest] = mean, 0.0
                times[0], times[1], queue[i, 0] = captured, t, np.nan
            x[:tracks] = np.concatenate([position, velocity])
            discrete_state.set_value(x)

        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, update)

        def estimate(context) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
            position, velocity, times, _ = split(context.get_discrete_state_vector().value())
            t = context.get_time()
            rows = np.zeros((m, MOTION_SIZE))
            margin = np.zeros(m)
            if np.isnan(times[0]):
                rows[:, :c] = UNSEEN_DISTANCE_M
                tau = np.inf
            else:
                tau = t - times[0]
                rows[:, :c] = (position + velocity * tau).reshape(m, c)
                rows[:, c:2 * c] = velocity.reshape(m, c)
                held = min(max(tau, frame_horizon), horizon_cap)
                margin[:] = static_margin(int(times[4]), sensor.noise, sensor.sigmas)
                for (design, bound, obstacles), fixed in zip(groups, at_frame_horizon,
                                                             strict=True):
                    margin[obstacles] = fixed if held == frame_horizon else design.margin(
                        held, sensor.sigmas, bound)
            age = t - times[1] if not np.isnan(times[1]) else np.inf
            stale = float(not age <= sensor.stale_after)
            log = np.array([stale, age, tau, times[2], times[3], margin.max(initial=0.0)])
            return rows.ravel(), margin[pair_obstacle], np.array([stale]), log

        result = declare_result_cache(self, "estimate", estimate,
                                      {self.xd_ticket(), self.time_ticket()})
        for index, (name, size) in enumerate((
                ("estimated_motion", m * MOTION_SIZE), ("pair_margin", len(pair_obstacle)),
                ("stale", 1), ("perception_log", PERCEPTION_LOG_SIZE))):
            self.DeclareVectorOutputPort(
                name, size, lambda context, out, i=index: out.SetFromVector(
                    result.Eval(context)[i]), prerequisites_of_calc={result.ticket()})
