"""The scenario's person: a seated man in the arm's workspace, his motion, and the ISO/TS
15066 separation monitor that judges the run."""

from dataclasses import dataclass, field

from lwa4_drake.common.errors import one_line
from lwa4_drake.person.anthropometry import Percentile
from lwa4_drake.person.body import PART_NAMES
from lwa4_drake.person.motion_source import person_and_motion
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

    reaction_time T_r (s); human_speed (m/s) replaces every body part's directed speed
    when set (ISO 13855's 1.6 m/s; empty: the prescribed motion's own); intrusion
    distance C, human position uncertainty Z_d and robot position uncertainty Z_r (m).
    """

    reaction_time: float = 0.1
    human_speed: float | None = None
    intrusion_distance: float = 0.0
    human_uncertainty: float = 0.02
    robot_uncertainty: float = 0.001


@dataclass
class PersonSpec:
    """A seated person in the arm's workspace (person/, person/motion_source.py); off by
    default.

    seat_position (m) and seat_yaw_deg place the seat frame (person/body.py) relative to
    the arm's base; percentile (p5, p50, p95) chooses the body's dimensions
    (person/anthropometry.py); parts lists the body parts the arm avoids (all by
    default); motion is one of person/motions.py's, starting at motion_start (s), random
    drawn from seed with part speeds up to max_speed (m/s). The spoon (the tool) stops
    spoon_standoff (m) in front of the mouth (trajectory.target: mouth), and the tool's
    capsule (link 4) keeps tool_head_clearance (m) from the head instead of
    safety.clearance: it must come near the mouth, the other links must not. A bite counts
    as delivered when the spoon reaches the mouth's standoff within bite_time_budget (s) of
    the path's start (results/serving_metrics.py).
    """

    enabled: bool = False
    seat_position: list[float] = field(default_factory=lambda: [0.62, 0.0, -0.3])
    seat_yaw_deg: float = 180.0
    percentile: str = Percentile.P50.value
    parts: list[str] = field(default_factory=lambda: list(PART_NAMES))
    motion: str = MotionKind.STILL.value
    motion_start: float = 0.0
    seed: int = 0
    max_speed: float = DEFAULT_MAX_SPEED_M_S
    spoon_standoff: float = 0.07
    tool_head_clearance: float = 0.005
    bite_time_budget: float = 15.0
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
    m = h.monitor
    check.positive("person.monitor.reaction_time", m.reaction_time)
    if m.human_speed is not None:
        check.non_negative("person.monitor.human_speed", m.human_speed)
    for name in ("intrusion_distance", "human_uncertainty", "robot_uncertainty"):
        check.non_negative(f"person.monitor.{name}", getattr(m, name))
    try:  # the body and its motion, as the diagram will build them (milliseconds)
        person_and_motion(h)
    except (ValueError, RuntimeError) as error:
        check.fail("person.motion", one_line(error))
