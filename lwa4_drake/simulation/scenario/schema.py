"""The Scenario: every setting of one run, one dataclass a section, and the checks that
span sections."""

from dataclasses import dataclass, field

import numpy as np

from lwa4_drake.common.errors import one_line
from lwa4_drake.common.names import checked_name
from lwa4_drake.geometry.critical_points import DistanceModel
from lwa4_drake.person.body import PART_NAMES
from lwa4_drake.robot.arm import Robot, robot
from lwa4_drake.simulation.scenario.checks import MAX_DURATION_S, RangeCheck
from lwa4_drake.simulation.scenario.control import (
    AvoidanceSpec,
    ControllerKind,
    ControlSpec,
    DiffIkSpec,
    SafetySpec,
    check_avoidance,
    check_control,
    check_diffik,
    check_safety,
)
from lwa4_drake.simulation.scenario.model_error import ModelErrorSpec, check_model_error
from lwa4_drake.simulation.scenario.perception import PerceptionSpec, check_perception
from lwa4_drake.simulation.scenario.person import PersonSpec, check_person
from lwa4_drake.simulation.scenario.station import StationSpec, check_station
from lwa4_drake.simulation.scenario.task import (
    ObstacleSpec,
    TrajectorySpec,
    TrajectoryTarget,
    check_obstacles,
    check_trajectory,
)

MAX_LOG_SAMPLES = 1_000_000


@dataclass
class Scenario:
    """The top level of a scenario file.

    The sections below it are mappings of their own; every key has a default, and a key the
    schema does not know is an error.
    """

    #: The run's name: its folder under runs/ unless --out says otherwise (a safe name: 1-64
    #: letters, digits, '.', '_', '-' or '+', not starting with '.').
    name: str = "custom"
    #: Free text, kept in the resolved scenario.yaml.
    description: str = ""
    #: Named groups of settings (presets.py; `lwa4-sim presets` prints them), applied in
    #: order by loading, under the file's own keys.
    presets: list[str] = field(default_factory=list)
    #: The simulated time (s); with trajectory.time_scaling the run lasts
    #: trajectory.allowed_delay longer.
    duration: float = 5.0
    #: The arm: a shipped robot's name (lwa4, kinova_gen3) or the path of a NAME.robot.yaml
    #: beside its URDF, from the working directory (robot/arm.py).
    robot: str = "lwa4"
    #: The initial posture (deg), one angle a joint; left empty, the robot file's.
    q0_deg: list[float] | None = None
    #: The sphere obstacles of the scene, each a mapping of the keys obstacles[].
    obstacles: list[ObstacleSpec] = field(default_factory=list)
    #: The tip's path.
    trajectory: TrajectorySpec = field(default_factory=TrajectorySpec)
    #: The task-space law and its gains.
    control: ControlSpec = field(default_factory=ControlSpec)
    #: The null-space objective.
    avoidance: AvoidanceSpec = field(default_factory=AvoidanceSpec)
    #: The safety filter.
    safety: SafetySpec = field(default_factory=SafetySpec)
    #: The period (s) at which the series are logged, at least control.period (over LCM, a
    #: multiple of it).
    log_period: float = 0.001
    #: A run whose joint speed exceeds this (rad/s) is stopped as diverged.
    divergence_speed: float = 100.0
    #: task_space, the law (11)-(13) with its objective and filter, or drake_diffik, Drake's
    #: differential IK as a peer (the keys diffik.).
    controller: str = ControllerKind.TASK_SPACE.value
    #: Drake's differential IK recipe, used with controller: drake_diffik.
    diffik: DiffIkSpec = field(default_factory=DiffIkSpec)
    #: The seated person.
    person: PersonSpec = field(default_factory=PersonSpec)
    #: The scene as a camera sees it.
    perception: PerceptionSpec = field(default_factory=PerceptionSpec)
    #: What the plant has and the controller does not know.
    model_error: ModelErrorSpec = field(default_factory=ModelErrorSpec)
    #: The hardware path's timeouts.
    station: StationSpec = field(default_factory=StationSpec)

    @property
    def run_duration(self) -> float:
        """How long the run is simulated (s): the duration, and the allowed delay of a task
        whose path speed the filter may scale."""
        t = self.trajectory
        return self.duration + (t.allowed_delay if t.time_scaling else 0.0)

    @property
    def arm(self) -> Robot:
        """The robot that `robot` names."""
        return robot(self.robot)

    @property
    def q0(self) -> np.ndarray:
        """The initial posture (rad): q0_deg, or the robot file's."""
        return np.radians(self.q0_deg) if self.q0_deg is not None else self.arm.q0


def check_scenario(s: Scenario, source: str) -> None:
    """Range checks; the first problem found raises ScenarioError."""
    check = RangeCheck(source)
    checked_name(s.name, f"{source}: name")
    check.positive("duration", s.duration)
    if s.duration > MAX_DURATION_S:
        check.fail("duration", f"must be <= {MAX_DURATION_S:g} s, got {s.duration}")
    check.positive("log_period", s.log_period)
    if s.duration / s.log_period > MAX_LOG_SAMPLES:
        check.fail("log_period", f"gives more than {MAX_LOG_SAMPLES} samples over the duration: "
                                 f"{s.duration / MAX_LOG_SAMPLES:.3g} s at least")
    check.positive("divergence_speed", s.divergence_speed)
    try:
        arm = s.arm
    except ValueError as error:
        check.fail("robot", one_line(error))
    if s.q0_deg is not None:
        check.vector("q0_deg", s.q0_deg, arm.plant.num_positions())
    check_obstacles(s.obstacles, check)
    check_trajectory(s.trajectory, check)
    check_control(s.control, check)
    check_avoidance(s.avoidance, len(arm.links), check)
    check_safety(s.safety, check)
    if s.log_period < s.control.period:
        check.fail("log_period", f"must be >= control.period ({s.control.period})")
    check.choice("controller", s.controller, ControllerKind)
    if s.person.enabled:  # first: what a person rules out says most (drake_diffik, say)
        check_person_in_scene(s, check)
    if s.controller == ControllerKind.DRAKE_DIFFIK.value and s.trajectory.return_after is not None:
        check.fail("trajectory.return_after", "drake_diffik plays a single line: leave it empty")
    check_diffik(s.diffik, check)
    check_station(s.station, check)
    if s.trajectory.time_scaling and not s.safety.enabled:
        check.fail("trajectory.time_scaling", "the safety filter scales the path: it needs "
                                              "safety.enabled: true")
    if s.safety.joint_limits and not s.safety.enabled:
        check.fail("safety.joint_limits", "the limits are rows of the safety filter: they "
                                          "need safety.enabled: true")
    if s.safety.pfl and not (s.safety.enabled and s.person.enabled):
        check.fail("safety.pfl", "power and force limiting bounds the speed towards a person's "
                                 "body regions: it needs safety.enabled and person.enabled")
    if s.avoidance.posture_plan:
        check_posture_plan(s, check)
    if s.trajectory.target == TrajectoryTarget.MOUTH.value and not s.person.enabled:
        check.fail("trajectory.target", "mouth needs a person (person.enabled: true)")
    check_perception(s.perception, s.control.period, check)
    check_model_error(s.model_error, check)
    if s.model_error.any and s.controller != ControllerKind.TASK_SPACE.value:
        check.fail("model_error", "drake_diffik's plant is kinematic: model errors are the "
                                  "task-space controller's")
    if s.perception.enabled:
        check_perception_in_scene(s, check)


def check_perception_in_scene(s: Scenario, check: RangeCheck) -> None:
    """What perception asks of the rest: the filter's margins, and a path that can stop."""
    needs = (
        (s.controller == ControllerKind.TASK_SPACE.value,
         "drake_diffik's CollisionChecker holds the scene as it is, not as seen"),
        (s.safety.enabled, "the filter's clearances carry the tracker's margin: it needs "
                           "safety.enabled: true"),
        (s.trajectory.time_scaling, "a stale view stops the arm along its path: it needs "
                                    "trajectory.time_scaling: true"),
        (not s.avoidance.posture_plan, "the posture plan is made on the true scene before the "
                                       "run: leave avoidance.posture_plan off"),
    )
    for holds, why in needs:
        if not holds:
            check.fail("perception.enabled", why)


def check_posture_plan(s: Scenario, check: RangeCheck) -> None:
    """What avoidance.posture_plan asks of the rest (simulation/posture_plan.py)."""
    needs = (
        (s.trajectory.time_scaling, "the plan caps the path speed: it needs "
                                    "trajectory.time_scaling: true"),
        (not s.person.enabled, "the plan is made against static spheres, not a person"),
        (s.trajectory.return_after is None, "the plan covers the way out: leave "
                                            "trajectory.return_after empty"),
        (len(s.control.active_joints) == s.arm.plant.num_positions()
         and len(s.control.task_axes) == 3,
         "the plan places the whole tip with every joint: keep every joint active and the "
         "three task axes"),
        (s.controller == ControllerKind.TASK_SPACE.value,
         "the plan steers our controller's null space, not drake_diffik's"),
        (s.trajectory.approach_speed is None, "the plan caps the path speed itself: leave "
                                              "trajectory.approach_speed empty"),
    )
    for holds, why in needs:
        if not holds:
            check.fail("avoidance.posture_plan", why)


def check_person_in_scene(s: Scenario, check: RangeCheck) -> None:
    """The `person:` section, and what a person asks of the rest of the scenario."""
    check_person(s.person, check)
    if s.person.tool_head_clearance >= s.safety.activation_distance:
        check.fail("person.tool_head_clearance", f"must be < safety.activation_distance "
                                                 f"({s.safety.activation_distance})")
    if s.avoidance.distance_model != DistanceModel.CAPSULE.value:
        check.fail("avoidance.distance_model", "must be capsule with a person (the line model "
                                               "is the paper's, for point obstacles)")
    if s.controller != ControllerKind.TASK_SPACE.value:
        check.fail("controller", "drake_diffik cannot avoid a person: its CollisionChecker "
                                 "holds a static scene")
    names = {ob.name for ob in s.obstacles} & set(PART_NAMES)
    if names:
        check.fail("obstacles", f"names {', '.join(sorted(names))} are the person's body parts")
