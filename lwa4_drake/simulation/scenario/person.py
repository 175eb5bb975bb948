"""The scenario's person: a seated man in the arm's workspace, his motion, and the ISO/TS
15066 separation monitor that judges the run."""

from dataclasses import dataclass, field

from lwa4_drake.common.errors import one_line
from lwa4_drake.person.anthropometry import Percentile
from lwa4_drake.person.bite_transfer import check_lean
from lwa4_drake.person.body import PART_NAMES
from lwa4_drake.person.motion_bounds import EVERYDAY_ACCELERATION_M_S2
from lwa4_drake.person.motion_source import person_and_motion, take_bite
from lwa4_drake.person.motions import (
    DEFAULT_MAX_SPEED_M_S,
    ISO_13855_APPROACH_SPEED_M_S,
    MotionKind,
)
from lwa4_drake.simulation.scenario.checks import RangeCheck

#: The fastest body motion a scenario may prescribe (m/s): twice ISO 13855's approach speed.
MAX_PERSON_SPEED_M_S = 3.2
#: The slowest speed bound (m/s): a random motion's strokes stretch as 1/max_speed.
MIN_PERSON_SPEED_M_S = 0.05


@dataclass
class MonitorSpec:
    """The ISO/TS 15066 speed-and-separation monitor's parameters (person/separation_monitor.py).

    They are documented assumptions of the judgement after the run, not of the control.
    """

    #: T_r (s), the reaction time.
    reaction_time: float = 0.1
    #: When set (m/s), replaces every body part's directed speed (ISO 13855's 1.6 m/s; empty:
    #: the prescribed motion's own).
    human_speed: float | None = None
    #: C (m), the intrusion distance.
    intrusion_distance: float = 0.0
    #: Z_d (m), the human's position uncertainty.
    human_uncertainty: float = 0.02
    #: Z_r (m), the robot's position uncertainty.
    robot_uncertainty: float = 0.001


@dataclass
class TakeBiteSpec:
    """The person takes the bite (person/bite_transfer.py): once the spoon has held its
    standoff for `dwell` with him at rest, he leans in by person.spoon_standoff, holds and
    withdraws, his own motion paused meanwhile; off by default (the spoon holds its standoff
    and he does not move to it). The lean keeps person.max_speed and every part's everyday
    acceleration bound (checked)."""

    #: Lean in and take the bite.
    enabled: bool = False
    #: How long (s) the spoon holds its standoff, with him at rest, before he leans in.
    dwell: float = 0.5
    #: The lean in (s), minimum-jerk.
    lean_in: float = 1.0
    #: How long (s) he holds the lean.
    hold: float = 0.6
    #: The withdrawal (s), minimum-jerk.
    withdraw: float = 1.0


@dataclass
class PersonSpec:
    """A seated person in the arm's workspace (person/, person/motion_source.py); off by
    default.

    The tool's capsule (link 4) keeps tool_head_clearance from the head instead of
    safety.clearance: it must come near the mouth, the other links must not.
    """

    #: Seat a person in the scene.
    enabled: bool = False
    #: The seat frame's origin (m) relative to the arm's base (person/body.py).
    seat_position: list[float] = field(default_factory=lambda: [0.62, 0.0, -0.3])
    #: The seat frame's yaw (deg); 180 faces the arm.
    seat_yaw_deg: float = 180.0
    #: The body's dimensions: p5, p50 or p95 (person/anthropometry.py).
    percentile: str = Percentile.P50.value
    #: The body parts the arm avoids (all by default).
    parts: list[str] = field(default_factory=lambda: list(PART_NAMES))
    #: One of person/motions.py's motions.
    motion: str = MotionKind.STILL.value
    #: When the motion starts (s).
    motion_start: float = 0.0
    #: The seed of a random motion (or a meal).
    seed: int = 0
    #: The bound (m/s) on every body part's speed.
    max_speed: float = DEFAULT_MAX_SPEED_M_S
    #: How far (m) in front of the mouth the spoon (the tool) stops (trajectory.target:
    #: mouth); within ADA's 1-10 cm, the nearest the tool's 40 mm capsule allows.
    spoon_standoff: float = 0.07
    #: The person leans in and takes the bite.
    take_bite: TakeBiteSpec = field(default_factory=TakeBiteSpec)
    #: The clearance (m) the tool's capsule keeps from every part of the head.
    tool_head_clearance: float = 0.005
    #: A bite counts as delivered when the spoon reaches the mouth's standoff within this
    #: long (s) of the path's start (results/serving_metrics.py).
    bite_time_budget: float = 15.0
    #: The separation monitor's parameters.
    monitor: MonitorSpec = field(default_factory=MonitorSpec)


def check_person(h: PersonSpec, check: RangeCheck) -> None:
    """The `person:` section's own keys, and that its motion can be built."""
    check.vector("person.seat_position", h.seat_position, 3)
    check.finite("person.seat_yaw_deg", h.seat_yaw_deg)
    check.choice("person.percentile", h.percentile, Percentile)
    check.choice("person.motion", h.motion, MotionKind)
    check.time("person.motion_start", h.motion_start)
    if h.seed < 0:
        check.fail("person.seed", f"must be >= 0, got {h.seed}")
    check.finite("person.max_speed", h.max_speed)
    if not MIN_PERSON_SPEED_M_S <= h.max_speed <= MAX_PERSON_SPEED_M_S:
        check.fail("person.max_speed",
                   f"must be within {MIN_PERSON_SPEED_M_S}..{MAX_PERSON_SPEED_M_S} m/s (ISO "
                   f"13855's approach speed is {ISO_13855_APPROACH_SPEED_M_S}), got {h.max_speed}")
    check.distinct("person.parts", h.parts, PART_NAMES,
                   f"must be distinct body parts among {', '.join(PART_NAMES)}")
    check.positive("person.spoon_standoff", h.spoon_standoff)
    check.non_negative("person.tool_head_clearance", h.tool_head_clearance)
    check.positive("person.bite_time_budget", h.bite_time_budget)
    check.non_negative("person.take_bite.dwell", h.take_bite.dwell)
    for name in ("lean_in", "hold", "withdraw"):
        check.positive(f"person.take_bite.{name}", getattr(h.take_bite, name))
    m = h.monitor
    check.positive("person.monitor.reaction_time", m.reaction_time)
    if m.human_speed is not None:
        check.non_negative("person.monitor.human_speed", m.human_speed)
    for name in ("intrusion_distance", "human_uncertainty", "robot_uncertainty"):
        check.non_negative(f"person.monitor.{name}", getattr(m, name))
    try:  # the body and its motion, as the diagram will build them (milliseconds)
        body, _ = person_and_motion(h)
    except (ValueError, RuntimeError) as error:
        check.fail("person.motion", one_line(error))
    if h.take_bite.enabled:
        try:
            check_lean(body, take_bite(h), h.max_speed, EVERYDAY_ACCELERATION_M_S2)
        except ValueError as error:
            check.fail("person.take_bite", one_line(error))
