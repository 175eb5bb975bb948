"""The scene as a body tracker sees it: a block between the camera and the control.

Each frame that arrives from the camera (perception/camera.py: captured every `1/rate` s,
noisy, sometimes lost, `latency` s late) corrects the tracks (perception/tracker.py). At
every tick the block outputs the tracks predicted to the present as motion rows [start, end,
their velocities, zero accelerations] (geometry/critical_points.py's layout), each pair's
margin (the tracker's error bound at the prediction's horizon τ; for an obstacle known to be
static, the mean of its frames and its σ/√k: perception/tracker.py), and `stale`: no frame
has arrived for longer than `stale_after` (or none yet), on which the path makes a
protective stop (control/path_scaling.py). The horizon of the margin
is held at `stale_after` + latency + 1/rate: past it the arm stands still, and a margin
that kept growing would push it away from a person it can no longer see. Below, it is held
at latency + 1/rate, its largest while the frames come: a margin that grew within each frame
and dropped at each arrival would move every clearance by that sawtooth at the frame rate
(some 10 mm at 30 Hz), which the barrier, blind to the margin's rate, answers as an obstacle
that jumps. Each moving obstacle has the tracker of its own acceleration bound (the Kalman
filter of that bound: a head's smooths more than a hand's), the bound its margin assumes.

The control sees nothing but the frames (tested by moving the truth after the last frame).
The block's outputs depend on its state and the time only (the log's frame counts are the
camera's), so it adds no algebraic loop.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from lwa4_drake.common.caching import declare_result_cache
from lwa4_drake.common.jit import jit
from lwa4_drake.geometry.critical_points import MOTION_SIZE
from lwa4_drake.perception.camera import (
    FRAME_COUNTS,
    POINT_COORDINATES,
    SensorSettings,
    arrived_frames,
    frames_size,
    has_arrival,
)
from lwa4_drake.perception.tracker import (
    TrackerDesign,
    alpha_beta_correct,
    static_correct,
    static_margin,
)

#: Before its first frame a track sits this far away (m): no pair is near it.
UNSEEN_DISTANCE_M = 1e3
#: perception_log port: [stale, age of the newest frame (s), horizon τ (s), frames captured,
#: frames lost, the largest margin (m)]; its columns.
STALE, AGE, HORIZON, CAPTURED, LOST, LARGEST_MARGIN = range(6)
PERCEPTION_LOG_SIZE = 6
#: The least acceleration (m/s²) a tracker is designed for: a part bounded by 0 (a thigh on
#: the seat) still gets a filter that follows, its margin the noise's alone.
MIN_DESIGN_ACCELERATION = 0.1


@jit
def predicted_rows(position: np.ndarray, velocity: np.ndarray, tau: float, m: int, c: int
                   ) -> np.ndarray:
    """The tracks predicted τ ahead as motion rows (m × MOTION_SIZE, flat): [p + v τ, v, 0]."""
    rows = np.zeros(m * MOTION_SIZE)
    for k in range(m):
        for i in range(c):
            rows[k * MOTION_SIZE + i] = position[k * c + i] + velocity[k * c + i] * tau
            rows[k * MOTION_SIZE + c + i] = velocity[k * c + i]
    return rows


class ObservedScene(LeafSystem):
    """Input `frames` (a Camera's: perception/camera.py); outputs `estimated_motion`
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
        horizon_cap = sensor.stale_after + sensor.latency + 1.0 / sensor.rate
        # state: tracks [p (m·6), v (m·6)], [time of the last corrected frame's capture, time
        # of the last arrival, frames corrected]
        tracks = 2 * m * c
        at_rest = np.repeat(np.asarray(static, dtype=bool), c)  # the coordinates known static
        self.DeclareDiscreteState(BasicVector(np.concatenate([np.zeros(tracks),
                                                              [np.nan, np.nan, 0.0]])))
        self.frames_port = self.DeclareVectorInputPort("frames", frames_size(sensor, m))

        def split(x):
            return x[:m * c], x[m * c:tracks], x[tracks:]

        def update(context, discrete_state) -> None:
            frames = self.frames_port.Eval(context)
            if not has_arrival(frames):
                return  # no arrival at this tick: the state stays
            t = context.get_time()
            x = context.get_discrete_state_vector().value().copy()
            position, velocity, times = split(x)
            for captured, measured in zip(*arrived_frames(frames, sensor, m), strict=True):
                times[2] += 1
                if np.isnan(times[0]):  # a track starts at its first frame, at rest
                    position[:], velocity[:] = measured, 0.0
                else:
                    mean = static_correct(position[at_rest], times[2], measured[at_rest])
                    position[:], velocity[:] = alpha_beta_correct(
                        position, velocity, captured - times[0], measured, alpha, beta_rate)
                    position[at_rest], velocity[at_rest] = mean, 0.0
                times[0], times[1] = captured, t
            discrete_state.set_value(x)

        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, update)

        def margins(frames: int, held: float) -> tuple[np.ndarray, float]:
            """Each pair's margin and the largest obstacle's, at `frames` corrected and the
            horizon `held`."""
            margin = np.full(m, static_margin(frames, sensor.noise, sensor.sigmas))
            for (design, bound, obstacles), fixed in zip(groups, at_frame_horizon, strict=True):
                margin[obstacles] = fixed if held == frame_horizon else design.margin(
                    held, sensor.sigmas, bound)
            return margin[pair_obstacle], margin.max(initial=0.0)

        memo: dict[tuple[int, float], tuple[np.ndarray, float]] = {}  # (a tick's are reused)
        unseen = (np.concatenate([np.full((m, c), UNSEEN_DISTANCE_M),
                                  np.zeros((m, MOTION_SIZE - c))], axis=1).ravel(),
                  np.zeros(len(pair_obstacle)))

        def estimate(context) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
            position, velocity, times = split(context.get_discrete_state_vector().value())
            t = context.get_time()
            if np.isnan(times[0]):
                (rows, pair_margin), largest, tau = unseen, 0.0, np.inf
            else:
                tau = t - times[0]
                rows = predicted_rows(position, velocity, tau, m, c)
                key = (int(times[2]), min(max(tau, frame_horizon), horizon_cap))
                if key not in memo:
                    if len(memo) > 1:
                        memo.clear()
                    memo[key] = margins(*key)
                pair_margin, largest = memo[key]
            age = t - times[1] if not np.isnan(times[1]) else np.inf
            stale = float(not age <= sensor.stale_after)
            return rows, pair_margin, np.array([stale]), \
                np.array([stale, age, tau, 0.0, 0.0, largest])

        result = declare_result_cache(self, "estimate", estimate,
                                      {self.xd_ticket(), self.time_ticket()})
        for index, (name, size) in enumerate((
                ("estimated_motion", m * MOTION_SIZE), ("pair_margin", len(pair_obstacle)),
                ("stale", 1))):
            self.DeclareVectorOutputPort(
                name, size, lambda context, out, i=index: out.SetFromVector(
                    result.Eval(context)[i]), prerequisites_of_calc={result.ticket()})

        def log(context, out: BasicVector) -> None:  # the frame counts are the camera's
            row = result.Eval(context)[3].copy()
            row[[CAPTURED, LOST]] = self.frames_port.Eval(context)[:FRAME_COUNTS]
            out.SetFromVector(row)

        self.DeclareVectorOutputPort("perception_log", PERCEPTION_LOG_SIZE, log,
                                     prerequisites_of_calc={result.ticket(),
                                                            self.frames_port.ticket()})
