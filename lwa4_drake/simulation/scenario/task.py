"""The scenario's task: the obstacles and the tip's trajectory (Fig. 11, Section 6)."""

from dataclasses import dataclass, field
from enum import Enum

from lwa4_drake.common.names import checked_name
from lwa4_drake.simulation.scenario.checks import RangeCheck


@dataclass
class ObstacleSpec:
    """An obstacle: a sphere, fixed in the world.

    Radius 0 is the paper's point obstacle.
    """

    #: Its name in the reports, figures and replay (a safe name, unique in the scene).
    name: str = "ob"
    #: Its centre (m) in the world frame.
    position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    #: Its radius (m); 0 is a point.
    radius: float = 0.0


class TrajectoryTarget(str, Enum):
    """Where the tip's line ends: a given displacement, or in front of the person's mouth."""

    DISPLACEMENT = "displacement"
    MOUTH = "mouth"


@dataclass
class TrajectorySpec:
    """The tip's path: a straight line from the initial tip position, trapezoidal speed (Fig. 11).

    A zero displacement holds the tip where it starts (Section 6.1).
    """

    #: The line (m, world frame) from the initial tip position to its end.
    displacement: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    #: The trapezoid's top speed along the line (m/s).
    peak_speed: float = 0.24
    #: The trapezoid's acceleration and deceleration (m/s²).
    acceleration: float = 0.5
    #: When the tip starts to move (s); it holds its start until then.
    start_time: float = 0.0
    #: displacement, or mouth: the line ends in front of the person's mouth (his neutral
    #: pose), person.spoon_standoff along the face's forward direction.
    target: str = TrajectoryTarget.DISPLACEMENT.value
    #: Wait this long (s) at the end, then come back along the same line (empty: stay).
    return_after: float | None = None
    #: The path speed becomes the safety filter's to slow, stop or reverse
    #: (control/path_scaling.py; the joint limits and the path scaling): needs
    #: safety.enabled.
    time_scaling: bool = False
    #: With time_scaling, the run lasts this much longer (s) than `duration`, so that a
    #: slowed task can still finish.
    allowed_delay: float = 0.0
    #: With time_scaling, the speed (m/s) at the mouth: the last approach_distance of the
    #: way out at a speed falling linearly from peak_speed to it, a spoon slowing as it nears
    #: the mouth (assistive feeding: 0.15 m/s, then 0.06 m/s; empty: no slow approach).
    approach_speed: float | None = None
    #: The stretch (m) before the line's end over which the slow approach slows the path.
    approach_distance: float = 0.1


def check_obstacles(obstacles: list[ObstacleSpec], check: RangeCheck) -> None:
    names = [ob.name for ob in obstacles]
    for i, ob in enumerate(obstacles):
        check.vector(f"obstacles[{i}].position", ob.position, 3)
        check.non_negative(f"obstacles[{i}].radius", ob.radius)
        checked_name(ob.name, f"{check.source}: obstacles[{i}].name")
        if names.count(ob.name) > 1:
            check.fail(f"obstacles[{i}].name", f"must be unique, got {ob.name!r} twice")


def check_trajectory(t: TrajectorySpec, check: RangeCheck) -> None:
    check.vector("trajectory.displacement", t.displacement, 3)
    check.positive("trajectory.peak_speed", t.peak_speed)
    check.positive("trajectory.acceleration", t.acceleration)
    check.non_negative("trajectory.start_time", t.start_time)
    check.choice("trajectory.target", t.target, TrajectoryTarget)
    if t.return_after is not None:
        check.non_negative("trajectory.return_after", t.return_after)
    check.time("trajectory.start_time", t.start_time)
    check.time("trajectory.return_after", t.return_after or 0.0)
    check.time("trajectory.allowed_delay", t.allowed_delay)
    check.positive("trajectory.approach_distance", t.approach_distance)
    if t.approach_speed is not None:
        check.positive("trajectory.approach_speed", t.approach_speed)
        if t.approach_speed > t.peak_speed:
            check.fail("trajectory.approach_speed", f"must be <= trajectory.peak_speed "
                                                    f"({t.peak_speed}), got {t.approach_speed}")
        if not t.time_scaling:
            check.fail("trajectory.approach_speed", "the slow approach is a cap on the scaled "
                                                    "path: it needs trajectory.time_scaling: true")
