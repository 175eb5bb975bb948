"""The scenario's perception: the obstacles and the person as a camera and a tracker see them
(perception/observer.py); off by default, and then nothing of it is built."""

from dataclasses import dataclass, field
from enum import Enum

from lwa4_drake.simulation.scenario.checks import RangeCheck

#: Bounds that keep the sensor a sensor (our choices: a depth camera runs at 15-90 Hz; a
#: body tracker's latency is 50-150 ms; its noise a few mm).
MAX_LATENCY_S = 1.0
MAX_NOISE_M = 0.1
MAX_ACCELERATION_M_S2 = 50.0


class PartBounds(str, Enum):
    """The accelerations a body part's margin assumes (person/motion_bounds.py)."""

    EVERYDAY = "everyday"  # each part's own, from the everyday motions of a meal
    RANDOM = "random"  # each part's own, from draws of the adversarial random motion
    UNIFORM = "uniform"  # max_acceleration for every part


@dataclass
class FaceCameraSpec:
    """A second, faster camera that watches the face (perception/fused_view.py): the head's
    tracks and margins are its own, the tool-face pair's among them. Off by default; its
    other settings (dropout, outage, stale_after, the tracker's design) are the body
    camera's."""

    #: Watch the head with this camera instead of the body camera.
    enabled: bool = False
    #: Its frames a second (Hz; a depth camera of the RealSense class gives 60-90).
    rate: float = 90.0
    #: How late (s) its frame arrives after its capture (20-33 ms for such a camera).
    latency: float = 0.02
    #: Its Gaussian noise (m) on each coordinate of the head's tracked points.
    noise: float = 0.003


@dataclass
class PerceptionSpec:
    """The scene observed, not known: frames of the obstacles and the body parts, tracked.

    The filter's clearances grow by the tracker's error bound (perception/tracker.py); a
    stale view makes the path stop.
    """

    #: Observe the scene through a camera and a tracker, not know it.
    enabled: bool = False
    #: Frames a second (Hz).
    rate: float = 30.0
    #: How late (s) a frame arrives after its capture.
    latency: float = 0.05
    #: Gaussian noise (m) on each coordinate of every tracked point.
    noise: float = 0.003
    #: The probability that a frame is lost.
    dropout: float = 0.0
    #: [start, end] (s): every frame captured within it is lost (empty: none).
    outage: list[float] = field(default_factory=list)
    #: The seed of the noise and the losses (frame k draws from (seed, k)).
    seed: int = 0
    #: With no frame for this long (s), or none yet, the path makes a protective stop; it
    #: resumes once frames are fresh again.
    stale_after: float = 0.2
    #: The protective stop's deceleration along the path (m/s²; our choice: 1 m/s² stops
    #: the spoon's 0.15 m/s within 11 mm and 0.15 s, well within the joints' torques).
    stop_deceleration: float = 1.0
    #: The accelerations (m/s²) the tracker is designed for, a_max (our choice: a feeding
    #: motion's strokes reach 1-3 m/s²; person/motions.py).
    max_acceleration: float = 3.0
    #: z: the clearances grow by z σ of the tracker's noise plus its acceleration bound.
    margin_sigmas: float = 3.0
    #: The accelerations the body parts' margins assume: everyday, each part's own bound over
    #: the everyday motions of a meal (a head 1.4 m/s², a hand 3.7: person/motion_bounds.py);
    #: random, each part's own over draws of the adversarial random motion (a head 3.5, a
    #: hand 9.3); or uniform, max_acceleration for every part.
    part_bounds: str = PartBounds.EVERYDAY.value
    #: A second, faster camera on the head.
    face: FaceCameraSpec = field(default_factory=FaceCameraSpec)


def check_perception(p: PerceptionSpec, control_period: float, check: RangeCheck) -> None:
    """The `perception:` section's own keys (the section is checked even when off)."""
    _check_camera("perception", p.rate, p.latency, p.noise, p.stale_after, control_period,
                  check)
    check.finite("perception.dropout", p.dropout)
    if not 0.0 <= p.dropout < 1.0:
        check.fail("perception.dropout", f"must be within [0, 1), got {p.dropout}")
    if p.outage:
        check.vector("perception.outage", p.outage, 2)
        if not 0.0 <= p.outage[0] < p.outage[1]:
            check.fail("perception.outage", f"must be [start, end] with 0 <= start < end, got "
                                            f"{p.outage}")
    if p.seed < 0:
        check.fail("perception.seed", f"must be >= 0, got {p.seed}")
    check.positive("perception.stop_deceleration", p.stop_deceleration)
    check.non_negative("perception.max_acceleration", p.max_acceleration)
    if p.max_acceleration > MAX_ACCELERATION_M_S2:
        check.fail("perception.max_acceleration",
                   f"must be <= {MAX_ACCELERATION_M_S2} m/s², got {p.max_acceleration}")
    check.non_negative("perception.margin_sigmas", p.margin_sigmas)
    check.choice("perception.part_bounds", p.part_bounds, PartBounds)
    _check_camera("perception.face", p.face.rate, p.face.latency, p.face.noise, p.stale_after,
                  control_period, check)


def _check_camera(section: str, rate: float, latency: float, noise: float, stale_after: float,
                  control_period: float, check: RangeCheck) -> None:
    """A camera's rate (at most the control's), latency and noise, and that stale_after is
    longer than its frame."""
    check.positive(f"{section}.rate", rate)
    if rate > 1.0 / control_period:
        check.fail(f"{section}.rate", f"must be <= the control rate ({1.0 / control_period:g} "
                                      f"Hz), got {rate}")
    check.non_negative(f"{section}.latency", latency)
    if latency > MAX_LATENCY_S:
        check.fail(f"{section}.latency", f"must be <= {MAX_LATENCY_S} s, got {latency}")
    check.non_negative(f"{section}.noise", noise)
    if noise > MAX_NOISE_M:
        check.fail(f"{section}.noise", f"must be <= {MAX_NOISE_M} m, got {noise}")
    check.positive("perception.stale_after", stale_after)
    if stale_after <= 1.0 / rate:
        check.fail("perception.stale_after", f"must be longer than a frame (1/rate = "
                                             f"{1.0 / rate:.4g} s), got {stale_after}")
