"""Scenario -> the wired Drake diagram (plant + scene graph + blocks + loggers).

    TrajectorySource ──[x_d, ẋ_d, ẍ_d]──► TaskSpaceController ──τ──► ZOH ──► plant
    plant ──state──► NullSpaceObjective ◄──query── scene graph
    NullSpaceObjective ──objective (g, ġ, …)──► TaskSpaceController
    plant ──state──► TaskSpaceController (M, N, J, J̇)

With `safety.enabled`, the SafetyFilter sits between the controller and the
hold (nominal torque and acceleration in, filtered torque out), fed by the
objective's "clearance" port. With `trajectory.time_scaling`, PathScaling plays the
path in place of the TrajectorySource, and the filter chooses its acceleration:

    PathScaling ──desired_motion──► controller;  ──path_state──► SafetyFilter
    SafetyFilter ──path_acceleration──► PathScaling (its discrete update)

With `avoidance.posture_plan`, a plan made before the run (simulation/posture_plan.py)
that reaches the path's end caps the path's speed, and a PostureGuide puts its pull in
place of the objective's g (a plan that stops short is not followed: the run is the
reactive one):

    NullSpaceObjective ──objective──► PostureGuide ──objective──► controller
    PathScaling ──path_state──► PostureGuide

With a person, PersonMotion poses the body parts
in the scene graph and feeds their motion to the objective block:

    PersonMotion ──geometry_pose──► scene graph;  ──body_motion──► NullSpaceObjective
    plant ──body_poses──► PersonMotion ──bite_taken──► PathScaling  (with person.take_bite)

With a `model_error:` section (simulation/model_error.py), the plant carries what the
controller does not know (a payload, scaled masses, friction, torque noise), the control
reads quantized encoders and its torque comes whole periods late; the logs keep the truth.

With `perception.enabled`, the control sees the scene through a camera and an
ObservedScene, the tracker of its frames (perception/camera.py, perception/observer.py;
simulation/perceived_scene.py wires them): every obstacle's motion, static or not, comes
from the tracker, the filter's clearances grow by its margin, and a stale view stops the
path. A second objective block on the truth, which drives nothing, gives the logged
distances: metrics, figures and the replay judge the truth.

    truth ──true_motion──► Camera ──frames──► ObservedScene ──estimated_motion──► objective
    ObservedScene ──pair_margin──► SafetyFilter;  ──stale──► PathScaling
(with perception.face, a second ObservedScene watches the head and a FusedView takes the
head's tracks and margins from it: perception/fused_view.py)

Vector ports only. The controller's (or the filter's) torque is sampled and held every control
period, as a digital controller would (the paper: 10 ms; our default: 1 ms);
the plant is continuous (time_step = 0) and exact. Three loggers record the
plant state, the held torque and the controller's log, which carries the
objective's vector too (and a fourth the filter's log).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import (
    LogVectorOutput,
    TrajectorySource,
    VectorLogSink,
    ZeroOrderHold,
)
from pydrake.trajectories import PiecewisePolynomial

from lwa4_drake.control.compiled.system import CompiledController
from lwa4_drake.control.law.damping import Damping
from lwa4_drake.control.law.disturbance_observer import DisturbanceObserver
from lwa4_drake.control.law.system import (
    ControllerSettings,
    NonlinearTerms,
    NullSpaceLaw,
    TaskSpaceController,
)
from lwa4_drake.control.law.tool_load import ToolLoad
from lwa4_drake.control.objective.guide import PostureGuide, PosturePlan
from lwa4_drake.control.objective.system import NullSpaceObjective
from lwa4_drake.control.objective.weights import DistanceWeight, Objective
from lwa4_drake.control.path_scaling import PathScaling, ScaledPath, SpeedCap
from lwa4_drake.control.safety.contact_speed import REGION_FIELDS
from lwa4_drake.control.safety.system import SafetyFilter, SafetySettings
from lwa4_drake.geometry.critical_points import DistanceModel, PairTable
from lwa4_drake.person.body import POSE_NAMES
from lwa4_drake.person.contact_limits import region_row
from lwa4_drake.person.head import HEAD_PARTS
from lwa4_drake.person.motion_source import PersonMotion, seated_body
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.robot.limits import joint_limits
from lwa4_drake.simulation.model_error import (
    add_joint_disturbances,
    delayed,
    measured_state,
)
from lwa4_drake.simulation.perceived_scene import add_cameras, add_view
from lwa4_drake.simulation.posture_plan import plan_along_path
from lwa4_drake.simulation.scenario import AXES, Runtime, Scenario, TrajectoryTarget
from lwa4_drake.simulation.scenario.model_error import MAX_PAYLOAD_KG
from lwa4_drake.simulation.scene import Scene, add_scene


@dataclass
class Handles:
    """The systems inside a built diagram, for setting up and reading a run."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    controller: TaskSpaceController | CompiledController  # (the compiled block is all three)
    objective: NullSpaceObjective | CompiledController
    trajectory: TrajectorySource | PathScaling  # the latter with trajectory.time_scaling
    desired_path: PiecewisePolynomial  # the nominal [x_d, ẋ_d, ẍ_d]: what `trajectory` plays
    hold: ZeroOrderHold
    safety: SafetyFilter | CompiledController | None
    pair_table: PairTable
    chain: ChainKinematics
    loggers: dict[str, VectorLogSink]
    q0: np.ndarray
    tip0: np.ndarray
    person: PersonMotion | None = None
    pair_clearances: np.ndarray | None = None  # (p,) d_s of each pair
    posture_plan: PosturePlan | None = None  # with avoidance.posture_plan
    #: With perception: the objective block on the true scene (logged, drives nothing).
    true_objective: NullSpaceObjective | None = None
    observer: LeafSystem | None = None  # the view the control has (ObservedScene, FusedView)
    model: ModelInstanceIndex | None = None  # the arm's, in `plant`


def tool_load(scenario: Scenario, plant: MultibodyPlant, model: ModelInstanceIndex
              ) -> ToolLoad | None:
    """The load the controller's model holds at the tool, with control.load_observer."""
    if not scenario.control.load_observer > 0:
        return None
    return ToolLoad(plant, plant.GetFrameByName(scenario.arm.tool_frame, model),
                    scenario.control.load_point)


def controller_settings(scenario: Scenario) -> ControllerSettings:
    """The law's settings; with the safety filter's joint limits, the null-space velocity
    target saturated at the speed rows' target (the robot's URDF speeds)."""
    c = scenario.control
    return ControllerSettings(
        kp=c.gains.kp,
        kv=c.gains.kv,
        kn=c.gains.kn,
        nonlinear_terms=NonlinearTerms(c.nonlinear_terms),
        null_space=NullSpaceLaw(c.null_space),
        damping=Damping(c.damping_threshold, c.max_damping),
        active_joints=tuple(sorted(j - 1 for j in c.active_joints)),
        task_rows=tuple(sorted(AXES.index(a) for a in c.task_axes)),
        divergence_speed=scenario.divergence_speed,
        ki=c.gains.ki,
        integral_limit=c.gains.integral_limit,
        disturbance_input=c.disturbance_observer > 0,
        null_space_speed_limits=tuple(scenario.safety.speed_target
                                      * joint_limits(scenario.arm.plant).velocity)
        if scenario.safety.enabled and scenario.safety.joint_limits else None,
    )


def pair_clearances(scenario: Scenario, table: PairTable) -> np.ndarray:
    """d_s of each pair: safety.clearance, but person.tool_head_clearance for the tool's
    capsule (the robot file's tool_link) against the head's parts (the cranium, the face, the
    nose and the jaw: person/head.py), which the spoon must come near."""
    tool_link = scenario.arm.tool_link
    tool_head = [table.links[i].name == tool_link and table.obstacles[j].name in HEAD_PARTS
                 and table.obstacles[j].moving
                 for i, j in zip(table.link_of_pair, table.obstacle_of_pair, strict=True)]
    return np.where(tool_head, scenario.person.tool_head_clearance, scenario.safety.clearance)


def contact_regions(scenario: Scenario, table: PairTable | None) -> np.ndarray:
    """(p, REGION_FIELDS) each pair's body region for the filter's power and force limiting
    (a sphere's row has F = inf: none), or none without safety.pfl or a table."""
    f = scenario.safety
    if not f.pfl or table is None:
        return np.zeros((0, REGION_FIELDS))
    none = (np.inf, 1.0, 1.0, np.inf)
    return np.array([region_row(ob.name, f.pfl_transient, f.pfl_face_speed) if ob.moving
                     else none for ob in (table.obstacles[j] for j in table.obstacle_of_pair)],
                    dtype=float).reshape(-1, REGION_FIELDS)


def safety_settings(scenario: Scenario, plant: MultibodyPlant, table: PairTable | None = None
                    ) -> SafetySettings:
    """The filter's settings; without a `table`, every pair has d_s = safety.clearance. The
    filter holds each d_s + safety.robot_margin (Z_r); the runs are judged on d_s."""
    f, limits = scenario.safety, joint_limits(plant)
    urdf_speeds = f.joint_speed_limits or f.joint_limits
    return SafetySettings(
        clearances=(pair_clearances(scenario, table) if table is not None else
                    np.array(f.clearance)) + f.robot_margin,
        activation_distance=f.activation_distance, k0=f.k0,
        k1=f.k1 if f.k1 is not None else 2.0 * float(np.sqrt(f.k0)),
        task_may_yield=f.task_may_yield, yield_weight=f.yield_weight, effort=limits.effort,
        speed_limits=limits.velocity if urdf_speeds else np.full(
            plant.num_velocities(), f.speed_bound), speed_gain=f.speed_gain,
        joint_speed_limits=urdf_speeds, inertia_floor=f.inertia_floor,
        control_period=scenario.control.period,
        hard_limits=f.joint_limits, position_lower=limits.position_lower,
        position_upper=limits.position_upper, position_k0=f.position_k0,
        speed_target=f.speed_target,
        position_k1=f.position_k1, scaled_path=scenario.trajectory.time_scaling,
        path_weight=f.path_weight, contact_regions=contact_regions(scenario, table),
        pfl_speed_target=f.pfl_speed_target,
        limit_error_time_constant=f.limit_error_time_constant,
        margin_input=scenario.perception.enabled,
        pair_radii=pair_radii(table) if table is not None else np.zeros(0))


def pair_radii(table: PairTable) -> np.ndarray:
    """r_link + r_obstacle of each pair (m)."""
    geometry = table.geometry
    return geometry["link_radius"] + geometry["obstacle_radius"][geometry["obstacle"]]


def distance_weight(scenario: Scenario) -> DistanceWeight:
    a = scenario.avoidance
    return DistanceWeight(Objective(a.objective), a.decay_length, a.distance_floor)


@dataclass
class Controls:
    """The controller half of a diagram: path, objective, law, filter (guide, observer), fed
    by a scene's measured state, query and body motion; `torque` is what the plant is to be
    given."""

    trajectory: TrajectorySource | PathScaling
    desired_path: PiecewisePolynomial
    objective: NullSpaceObjective | CompiledController
    controller: TaskSpaceController | CompiledController
    safety: SafetyFilter | CompiledController | None
    torque: OutputPort
    logged: dict[str, OutputPort]  # the controller's logs, in build_diagram's order
    posture_plan: PosturePlan | None
    true_objective: NullSpaceObjective | None = None
    observer: LeafSystem | None = None  # the view the control has (ObservedScene, FusedView)


def add_controls(builder: DiagramBuilder, scenario: Scenario, scene: Scene, state: OutputPort,
                 truth: OutputPort | None, table: PairTable, chain: ChainKinematics,
                 q0: np.ndarray, tip0: np.ndarray,
                 frames: dict[str, OutputPort] | None = None) -> Controls:
    """Add the scenario's controller, fed by the measured `state` [q; q̇] and the `scene`'s
    query and body motion: the half of build_diagram a controller process runs (hardware/).
    `truth`: the true state, for the logged true distances where the control's are not
    (None: not the controller's to know); `frames`: with perception, the cameras' frames by
    camera name (None: cameras on the scene's truth, in process)."""
    plant, scene_graph, n = scene.plant, scene.scene_graph, chain.num_joints
    t = scenario.trajectory
    plan = plan_along_path(scenario, tip0, line_displacement(scenario, tip0)) \
        if scenario.avoidance.posture_plan else None
    followed = plan is not None and plan.complete  # else the run is the reactive one
    line = scaled_path(scenario, tip0, SpeedCap(
        plan.arc, plan.speed_cap(joint_limits(plant).velocity)) if followed else None)
    path = line.polynomial()
    perceived = scenario.perception.enabled
    # the spoon goes home once the bite is off it (a path with a way back, in process: the
    # controller process's tracked person takes no bite)
    bites = scene.person is not None and scene.person.bite is not None \
        and line.return_after is not None
    if t.time_scaling:
        trajectory = builder.AddNamedSystem("scaled_path", PathScaling(
            line, scenario.control.period,
            scenario.perception.stop_deceleration if perceived else None, returns_on_bite=bites))
        motion_port = trajectory.GetOutputPort("desired_motion")
        if bites:
            builder.Connect(scene.person.GetOutputPort("bite_taken"), trajectory.bite_port)
    else:
        trajectory = builder.AddNamedSystem(
            "trapezoidal_trajectory", TrajectorySource(path, output_derivative_order=2))
        motion_port = trajectory.get_output_port()

    seen = replace(table, perceived=True) if perceived else table
    filtered = scenario.safety.enabled
    load = tool_load(scenario, plant, scene.model)
    compiled = scenario.control.runtime == Runtime.COMPILED.value
    if compiled:
        objective = controller = builder.AddNamedSystem(
            "compiled_controller (11), (17), CBF", CompiledController(
                plant, chain, seen, q0, controller_settings(scenario), scenario.control.period,
                distance_weight(scenario), DistanceModel(scenario.avoidance.distance_model),
                scenario.avoidance.escape_velocity, scenario.avoidance.look_ahead_time,
                safety_settings(scenario, plant, table) if filtered else None, load,
                plan if followed else None, scenario.avoidance.posture_gain))
        obstacle_motion = controller.obstacle_port
    else:
        objective = objective_block(builder, scenario, chain,
                                    f"{scenario.avoidance.objective}_objective (17)", seen,
                                    filtered)
        controller = builder.AddNamedSystem(
            "task_space_controller (11)",
            TaskSpaceController(plant, chain, q0, controller_settings(scenario),
                                scenario.control.period, objective.layout.size,
                                with_model=filtered, load=load),
        )
        builder.Connect(state, objective.state_port)
        builder.Connect(scene_graph.get_query_output_port(), objective.query_port)
        objective_port = objective.GetOutputPort("objective")
        if followed:
            guide = builder.AddNamedSystem("posture_guide", PostureGuide(
                plan, scenario.avoidance.posture_gain, objective.layout.size))
            builder.Connect(objective_port, guide.objective_port)
            builder.Connect(state, guide.state_port)
            builder.Connect(trajectory.GetOutputPort("path_state"), guide.path_port)
            objective_port = guide.GetOutputPort("objective")
        builder.Connect(objective_port, controller.objective_port)
        obstacle_motion = objective.motion_port
    builder.Connect(state, controller.state_port)
    builder.Connect(motion_port, controller.motion_port)
    logged = {"controller": controller.GetOutputPort("controller_log")}
    true_objective = observer = None
    if truth is not None and logs_true_distances(scenario):
        true_objective = add_true_distances(builder, scenario, scene, table, chain, truth)
        logged["truth"] = true_objective.GetOutputPort("objective")
    if perceived:
        observer = add_view(builder, scenario, table, frames if frames is not None else
                            add_cameras(builder, scenario, table, scene.person))
        builder.Connect(observer.GetOutputPort("estimated_motion"), obstacle_motion)
        logged |= {"perception": observer.GetOutputPort("perception_log"),
                   "margin": observer.GetOutputPort("pair_margin")}
        builder.Connect(observer.GetOutputPort("stale"), trajectory.stop_port)
    elif scene.person is not None:  # the control knows the body parts' motion
        builder.Connect(scene.person.GetOutputPort("body_motion"), obstacle_motion)
    torque = controller.GetOutputPort("torque")
    safety = None
    if filtered:
        if compiled:
            safety = controller
            margin_port, path_port = controller.margin_port, controller.path_port
        else:
            safety = builder.AddNamedSystem("safety_filter (CBF)", SafetyFilter(
                n, table.num_pairs, controller.settings, safety_settings(scenario, plant,
                                                                         table)))
            builder.Connect(state, safety.state_port)
            builder.Connect(torque, safety.torque_port)
            builder.Connect(controller.GetOutputPort("acceleration"), safety.acceleration_port)
            builder.Connect(controller.GetOutputPort("model"), safety.model_port)
            builder.Connect(objective.GetOutputPort("clearance"), safety.clearance_port)
            margin_port, path_port = safety.margin_port, safety.path_port
            torque = safety.GetOutputPort("torque")
        if perceived:
            builder.Connect(observer.GetOutputPort("pair_margin"), margin_port)
        logged["safety"] = safety.GetOutputPort("safety_log")
        if t.time_scaling:
            builder.Connect(trajectory.GetOutputPort("path_state"), path_port)
            builder.Connect(safety.GetOutputPort("path_acceleration"),
                            trajectory.acceleration_port)
            logged["path"] = trajectory.GetOutputPort("path_state")
    return Controls(trajectory, path, objective, controller, safety, torque, logged, plan,
                    true_objective, observer)


def objective_block(builder: DiagramBuilder, scenario: Scenario, chain: ChainKinematics,
                    name: str, pairs: PairTable, with_clearance: bool) -> NullSpaceObjective:
    """The scenario's NullSpaceObjective (17) of `pairs`, named `name`."""
    return builder.AddNamedSystem(name, NullSpaceObjective(
        chain, pairs, distance_weight(scenario), DistanceModel(scenario.avoidance.distance_model),
        scenario.avoidance.escape_velocity, with_clearance=with_clearance,
        look_ahead=scenario.avoidance.look_ahead_time))


def add_true_distances(builder: DiagramBuilder, scenario: Scenario, scene: Scene,
                       table: PairTable, chain: ChainKinematics, truth: OutputPort
                       ) -> NullSpaceObjective:
    """An objective block on the true state, the scene's query and the body parts' true
    motion, which drives nothing: its `objective` is what the logs judge where the control's
    distances are not the true ones (perception, encoders)."""
    true_objective = objective_block(builder, scenario, chain, "true_distances", table, False)
    builder.Connect(truth, true_objective.state_port)
    builder.Connect(scene.scene_graph.get_query_output_port(), true_objective.query_port)
    if scene.person is not None:
        builder.Connect(scene.person.GetOutputPort("body_motion"), true_objective.motion_port)
    return true_objective


def logs_true_distances(scenario: Scenario) -> bool:
    """Whether the control's distances are not the true ones (perception, encoders), so a
    run logs the true ones beside them."""
    return scenario.perception.enabled or scenario.model_error.encoder_resolution > 0


def add_disturbance_observer(builder: DiagramBuilder, scenario: Scenario,
                             plant: MultibodyPlant, controls: Controls, state: OutputPort,
                             torque_held: OutputPort) -> None:
    """The controller's disturbance (and load) observer, if it has one, on the measured
    `state` and the torque the arm is given (`torque_held`: the hold's, or the status's)."""
    controller = controls.controller
    if controller.disturbance_port is None:
        return
    observer = builder.AddNamedSystem("disturbance_observer", DisturbanceObserver(
        plant, scenario.control.period, scenario.control.disturbance_observer,
        joint_limits(plant).effort, scenario.control.coulomb_observer,
        controller.load, scenario.control.load_observer, MAX_PAYLOAD_KG))
    builder.Connect(state, observer.state_port)
    builder.Connect(torque_held, observer.torque_port)
    builder.Connect(observer.GetOutputPort("disturbance"), controller.disturbance_port)
    if controller.load_port is not None:
        builder.Connect(observer.GetOutputPort("load_mass"), controller.load_port)


def scene_model(scenario: Scenario, scene: Scene) -> tuple[PairTable, ChainKinematics,
                                                           np.ndarray, np.ndarray]:
    """The pair table, the chain, q0 and the tip at q0 of a scene."""
    table = PairTable.all_pairs(
        [scene.capsules[link] for link in scenario.avoidance.links], scene.obstacles
    )
    chain = ChainKinematics(scene.plant, scene.plant.GetFrameByName(scene.robot.tool_frame,
                                                                    scene.model))
    q0 = scenario.q0
    return table, chain, q0, chain(q0, np.zeros(chain.num_joints)).tip


def log_ports(builder: DiagramBuilder, logged: dict[str, OutputPort], period: float
              ) -> dict[str, VectorLogSink]:
    """A VectorLogSink named log_KEY on each port."""
    loggers = {}
    for key, port in logged.items():
        loggers[key] = LogVectorOutput(port, builder, period)
        loggers[key].set_name(f"log_{key}")
    return loggers


def build_diagram(scenario: Scenario, meshcat: Meshcat | None = None) -> tuple[Diagram, Handles]:
    """Wire the scenario's diagram; `meshcat` adds a visualizer (for replays)."""
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    plant, scene_graph, model = scene.plant, scene.scene_graph, scene.model
    table, chain, q0, tip0 = scene_model(scenario, scene)
    n = chain.num_joints
    truth = plant.get_state_output_port(model)  # the logs' and the true distances'
    state = measured_state(builder, truth, n, scenario)  # what the control reads
    add_joint_disturbances(builder, plant, truth, scenario)
    controls = add_controls(builder, scenario, scene, state, truth, table, chain, q0, tip0)
    hold = builder.AddNamedSystem(
        "zero_order_hold", ZeroOrderHold(scenario.control.period, plant.num_actuators())
    )
    builder.Connect(delayed(builder, controls.torque, n, scenario), hold.get_input_port())
    add_disturbance_observer(builder, scenario, plant, controls, state, hold.get_output_port())
    builder.Connect(hold.get_output_port(), plant.get_actuation_input_port(model))
    logged = {"state": truth, "torque": hold.get_output_port()} | controls.logged
    if scene.person is not None:
        logged["person"] = scene.person.GetOutputPort("pose")
    loggers = log_ports(builder, logged, scenario.log_period)
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(scenario.name)
    return diagram, Handles(plant, scene_graph, controls.controller, controls.objective,
                            controls.trajectory, controls.desired_path, hold, controls.safety,
                            table, chain, loggers, q0, tip0, scene.person,
                            pair_clearances(scenario, table), controls.posture_plan,
                            controls.true_objective, controls.observer, model)


def line_displacement(scenario: Scenario, tip0: np.ndarray) -> np.ndarray:
    """The tip's line: trajectory.displacement, or from tip0 to the spoon's stop in front of
    the person's mouth (trajectory.target: mouth)."""
    t = scenario.trajectory
    if t.target == TrajectoryTarget.MOUTH.value:
        return spoon_target(scenario) - tip0
    return np.asarray(t.displacement, dtype=float)


def scaled_path(scenario: Scenario, tip0: np.ndarray,
                speed_cap: SpeedCap | None = None) -> ScaledPath:
    """The scenario's line from tip0 (and back) as a path with its nominal trapezoid (and a
    posture plan's speed cap, or the slow approach of trajectory.approach_speed)."""
    t = scenario.trajectory
    displacement = line_displacement(scenario, tip0)
    if t.approach_speed is not None:
        speed_cap = SpeedCap.approach(float(np.linalg.norm(displacement)), t.peak_speed,
                                      t.approach_speed, t.approach_distance)
    return ScaledPath(tip0, displacement, t.peak_speed, t.acceleration, t.start_time,
                      t.return_after, speed_cap)


def spoon_target(scenario: Scenario) -> np.ndarray:
    """person.spoon_standoff in front of the mouth of the person's neutral pose."""
    body = seated_body(scenario.person)
    neutral = np.zeros(len(POSE_NAMES))
    return body.mouth_point(neutral) + scenario.person.spoon_standoff * body.facing(neutral)
