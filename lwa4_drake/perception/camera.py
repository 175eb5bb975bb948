"""The camera: frames of the scene's tracked points at a rate, noisy, sometimes lost, late.

Every `1/rate` s a frame captures every tracked point — the two ends of each obstacle's
segment (a sphere's are its centre), in the truth's motion rows — with Gaussian noise of
`noise` (m) per coordinate; it is lost with probability `dropout` or within an `outage`
[start, end] (s), and otherwise arrives `latency` s later. The noise and the losses of frame
k come from the generator seeded (seed, k) (and the camera's `stream`, for a second camera):
a run is reproducible, and its frames do not depend on when they are asked for.

The block is what a camera driver publishes: its output `frames` holds the frames that
arrive at the present tick, oldest first, with the camera's counts of frames captured and
lost. The tracker (perception/observer.py) corrects its tracks with them. In process the
two blocks are wired together; over LCM the station runs the camera and the controller the
tracker, the frames on the bus between them (hardware/).

A frame arriving at t_k is in `frames` in the context of t_k before the tick's update (the
update then forgets it), so a tracker's update at t_k corrects with it, as the frame's
arrival at t_k. With no latency the frame captured at t_k arrives at t_k: it is measured from
the input in the output itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from lwa4_drake.geometry.critical_points import MOTION_SIZE

#: A tick's time within this of a capture or an arrival counts as at it (s).
TIME_TOLERANCE_S = 1e-9
#: Coordinates tracked per obstacle: its segment's two ends.
POINT_COORDINATES = 6
#: `frames` port: [frames captured, frames lost, then per slot: capture time (NaN: empty),
#: the points (m · POINT_COORDINATES)]; where the slots start.
FRAME_COUNTS = 2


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

    @property
    def slots(self) -> int:
        """Frames in flight at most (captured, not yet arrived), and one arriving."""
        return int(math.ceil(self.latency * self.rate)) + 2


def frames_size(sensor: SensorSettings, num_obstacles: int) -> int:
    """The size of the `frames` vector of `num_obstacles` tracked obstacles."""
    return FRAME_COUNTS + sensor.slots * (1 + num_obstacles * POINT_COORDINATES)


def has_arrival(frames: np.ndarray) -> bool:
    """Whether a `frames` vector holds a frame (its first slot's capture time is not NaN)."""
    return not np.isnan(frames[FRAME_COUNTS])


def arrived_frames(frames: np.ndarray, sensor: SensorSettings, num_obstacles: int
                   ) -> tuple[np.ndarray, np.ndarray]:
    """The `frames` vector's arrivals: capture times (f,) and points (f, m · 6), oldest
    first."""
    slots = frames[FRAME_COUNTS:].reshape(sensor.slots, 1 + num_obstacles * POINT_COORDINATES)
    arrived = slots[~np.isnan(slots[:, 0])]
    return arrived[:, 0], arrived[:, 1:]


def capture(sensor: SensorSettings, frame: int, t: float, truth: np.ndarray
            ) -> np.ndarray | None:
    """Frame `frame`, captured at t of the truth's motion rows (m × MOTION_SIZE): the
    measured points, or None if it is lost."""
    generator = np.random.default_rng(
        [sensor.seed, frame] + ([sensor.stream] if sensor.stream else []))
    lost = generator.random() < sensor.dropout or (
        sensor.outage is not None and sensor.outage[0] <= t <= sensor.outage[1])
    c = POINT_COORDINATES
    points = truth.reshape(-1, MOTION_SIZE)[:, :c].ravel()
    measured = points + generator.normal(0.0, sensor.noise, points.size)
    return None if lost else measured


class Camera(LeafSystem):
    """Input `true_motion` (m × MOTION_SIZE, every obstacle's truth); output `frames`
    (frames_size): the frames arriving now, with the counts (module docstring). State: the
    next frame's index, the frames lost, the frames in flight [capture time, points]."""

    def __init__(self, sensor: SensorSettings, num_obstacles: int, period: float) -> None:
        super().__init__()
        m, c, slots = num_obstacles, POINT_COORDINATES, sensor.slots
        self.sensor, self.num_obstacles = sensor, m
        slot = 1 + m * c
        immediate = sensor.latency <= TIME_TOLERANCE_S  # a frame arrives as it is captured
        initial = np.concatenate([[0.0, 0.0], np.tile(np.concatenate([[np.nan], np.zeros(m * c)]),
                                                      slots)])
        self.DeclareDiscreteState(BasicVector(initial))
        self.true_motion_port = self.DeclareVectorInputPort("true_motion", m * MOTION_SIZE)

        def due(frame: float, t: float) -> bool:
            return frame / sensor.rate <= t + TIME_TOLERANCE_S

        def arriving(queue: np.ndarray, t: float) -> list[int]:
            """The slots whose frame arrives by t, oldest first (a loop: there are a few)."""
            ready = [i for i in range(slots)
                     if queue[i, 0] + sensor.latency <= t + TIME_TOLERANCE_S]  # (NaN: empty)
            return sorted(ready, key=lambda i: queue[i, 0]) if len(ready) > 1 else ready

        empty = np.full(FRAME_COUNTS + slots * slot, np.nan)  # (no frame: the counts alone)

        def calc(context, out: BasicVector) -> None:
            x, t = context.get_discrete_state_vector().value(), context.get_time()
            queue = x[FRAME_COUNTS:].reshape(slots, slot)
            delivered = arriving(queue, t)
            fresh = capture(sensor, int(x[0]), t, self.true_motion_port.Eval(context)) \
                if immediate and due(x[0], t) else None
            if not delivered and fresh is None:
                empty[:FRAME_COUNTS] = x[:FRAME_COUNTS]
                out.SetFromVector(empty)
                return
            frames = np.full((slots, slot), np.nan)
            frames[:len(delivered)] = queue[delivered]
            if fresh is not None:
                frames[len(delivered), 0], frames[len(delivered), 1:] = t, fresh
            out.SetFromVector(np.concatenate([x[:FRAME_COUNTS], frames.ravel()]))

        self.DeclareVectorOutputPort(
            "frames", frames_size(sensor, m), calc,
            prerequisites_of_calc={self.xd_ticket(), self.time_ticket(),
                                   self.true_motion_port.ticket()})

        def update(context, discrete_state) -> None:
            x, t = context.get_discrete_state_vector().value(), context.get_time()
            queue = x[FRAME_COUNTS:].reshape(slots, slot)
            delivered = arriving(queue, t)
            if not due(x[0], t) and not delivered:
                return  # no capture and no arrival at this tick: the state stays
            x = x.copy()
            queue = x[FRAME_COUNTS:].reshape(slots, slot)
            queue[delivered, 0] = np.nan
            if due(x[0], t):
                measured = capture(sensor, int(x[0]), t, self.true_motion_port.Eval(context))
                if measured is None:
                    x[1] += 1
                elif not immediate:
                    free = int(np.flatnonzero(np.isnan(queue[:, 0]))[0])
                    queue[free, 0], queue[free, 1:] = t, measured
                x[0] += 1
            discrete_state.set_value(x)

        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, update)
