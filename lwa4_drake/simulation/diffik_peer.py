"""The peer baseline: Drake's collision-constrained differential IK on the same arm.

    ToolPoseTarget ──X_d(t + Δt/2)──► DifferentialInverseKinematicsController ──q_c, v_c──►
    ZOH(Δt) ──[q_c; v_c]──► InverseDynamicsController (+ a_c = (v_k − v_{k−1})/Δt) ──τ──►
    ZOH(Δt) ──► plant (continuous, the same RK3 steps as `simulate`)

The differential IK system (SPEC §8) solves one OSQP QP a control period; its
recipe is `DiffIkSpec` (simulation/scenario/control.py). Its velocity is integrated by Drake's
controller (set_initial_position to q0), held, and tracked by Drake's C++
InverseDynamicsController with the scenario's kp, kv. The collision checker has
its own model of the same scene, with robot–robot pairs filtered before
Build(): FCL can loop forever on the arm's touching capsules (SPEC §6).

After the run, every logged q is replayed through the package's own critical
points (`compute_critical_points`), so the TimeSeries holds the same distances,
capsule distances, critical points and directions as a task-space run; the
null-space quantities (ė_N, g, damping) are zeros.

An infeasible QP makes Drake output zero velocity: the arm freezes. Every
control sample during the motion whose command is exactly zero is counted; if
any, the status is "frozen" and the message says for how long and from when.
OSQP prints to the C stdout on many solves, and Drake logs a warning per
infeasible solve: during the run fd 1 is pointed at /dev/null and Drake's log
level is raised to "error", so stdout stays clean.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat, MeshcatVisualizer
from pydrake.math import RigidTransform
from pydrake.multibody.inverse_kinematics import (
    DifferentialInverseKinematicsController,
    DifferentialInverseKinematicsSystem,
)
from pydrake.multibody.math import SpatialVelocity
from pydrake.planning import (
    DofMask,
    JointLimits,
    RobotDiagramBuilder,
    SceneGraphCollisionChecker,
)
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import (
    BusValue,
    Diagram,
    DiagramBuilder,
    EventStatus,
    LeafSystem,
)
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    MatrixGain,
    Multiplexer,
    VectorLogSink,
    ZeroOrderHold,
)

from lwa4_drake.control.trajectory import TrapezoidalProfile
from lwa4_drake.geometry.critical_points import (
    DistanceModel,
    PairQuery,
    PairTable,
    compute_critical_points,
)
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.simulation.scenario import DiffIkSpec, Scenario
from lwa4_drake.simulation.scene import Scene, add_scene, populate_scene
from lwa4_drake.simulation.stepping import simulator_config
from lwa4_drake.simulation.timeseries import TimeSeries

#: Position-only task: the (ωx, ωy, ωz, vx, vy, vz) mask of the tool frame's spatial velocity.
POSITION_AXES = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])
#: Clamp on the desired spatial velocity (rad/s, m/s): wide, the QP's constraints decide.
DESIRED_VELOCITY_LIMIT = 10.0


class ToolPoseTarget(LeafSystem):
    """The desired tool pose as a BusValue, sampled `lead` seconds ahead of the clock.

    The differential IK asks for the velocity that reaches X_d in one period;
    sampling half a period ahead centres that request on the held interval.
    """

    def __init__(self, key: str, start: RigidTransform, displacement: np.ndarray,
                 profile: TrapezoidalProfile, lead: float) -> None:
        super().__init__()
        length = float(np.linalg.norm(displacement))
        self._direction = np.asarray(displacement) / length if length > 0 else np.zeros(3)
        self.profile = profile
        self._key, self._start, self._lead = key, start, lead
        self.DeclareAbstractOutputPort("desired_poses", lambda: AbstractValue.Make(BusValue()),
                                       self._calc)

    def position(self, t: float) -> np.ndarray:
        return self._start.translation() + self.profile(t)[0] * self._direction

    def _calc(self, context, output) -> None:
        bus = output.get_mutable_value()
        position = self.position(context.get_time() + self._lead)
        bus.Set(self._key, AbstractValue.Make(RigidTransform(self._start.rotation(), position)))


def collision_checker(scenario: Scenario) -> tuple[SceneGraphCollisionChecker, Scene]:
    """A checker on its own model of the scene; robot–robot pairs filtered before Build()."""
    robot_builder = RobotDiagramBuilder(time_step=0.0)
    scene = populate_scene(robot_builder.plant(), robot_builder.scene_graph(), scenario)
    checker = SceneGraphCollisionChecker(
        model=robot_builder.Build(), robot_model_instances=[scene.model], edge_step_size=0.05,
        env_collision_padding=0.0, self_collision_padding=0.0,
        implicit_context_parallelism=False)
    return checker, scene


def scoped_frame(scene: Scene, frame: str) -> str:
    """A frame of the scene's arm by its scoped name, MODEL::FRAME."""
    return f"{scene.plant.GetModelInstanceName(scene.model)}::{frame}"


def recipe(spec: DiffIkSpec, checker_scene: Scene) -> DifferentialInverseKinematicsSystem.Recipe:
    """LeastSquaresCost (position axes), JointCenteringCost toward the nominal posture
    input (q0), CollisionConstraint, and the URDF's joint speed limits if asked."""
    dik = DifferentialInverseKinematicsSystem
    masks = {scoped_frame(checker_scene, checker_scene.robot.tool_frame): POSITION_AXES}
    ingredients = [
        dik.LeastSquaresCost(dik.LeastSquaresCost.Config(
            cartesian_qp_weight=spec.cartesian_weight, cartesian_axis_masks=masks)),
        dik.JointCenteringCost(dik.JointCenteringCost.Config(
            posture_gain=spec.centering_gain, cartesian_axis_masks=masks)),
        dik.CollisionConstraint(dik.CollisionConstraint.Config(
            safety_distance=spec.safety_distance, influence_distance=spec.influence_distance)),
    ]
    if spec.joint_velocity_limits:
        plant = checker_scene.plant
        ingredients.append(dik.JointVelocityLimitConstraint(
            dik.JointVelocityLimitConstraint.Config(),
            JointLimits(plant, DofMask(plant.num_positions(), True))))
    result = dik.Recipe()
    for ingredient in ingredients:
        result.AddIngredient(ingredient)
    return result


@contextlib.contextmanager
def quiet_solver() -> Iterator[None]:
    """OSQP's C stdout goes to /dev/null and Drake logs only errors, for the block's duration."""
    drake_log = logging.getLogger("drake")  # pydrake forwards Drake's C++ log here
    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    os.close(null)
    level = drake_log.level
    drake_log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        drake_log.setLevel(level)
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def simulate_diffik(
    scenario: Scenario,
    meshcat: Meshcat | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> TimeSeries:
    """Run the scenario's task under Drake's differential IK (module docstring);
    `meshcat` adds a visualizer, as in `simulate`."""
    with quiet_solver():
        return _simulate(scenario, meshcat, progress)


@dataclass
class PeerDiagram:
    """The built peer diagram and the parts a run sets up and reads."""

    diagram: Diagram
    scene: Scene
    controller: DifferentialInverseKinematicsController
    holds: tuple[ZeroOrderHold, ZeroOrderHold]  # [q_c; v_c] this tick and the previous one
    loggers: dict[str, VectorLogSink]
    target: ToolPoseTarget
    q0: np.ndarray


def build_peer_diagram(scenario: Scenario, meshcat: Meshcat | None = None) -> PeerDiagram:
    """Wire the diagram of the module docstring for `scenario`."""
    period = scenario.control.period
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    plant, model = scene.plant, scene.model
    n = plant.num_positions()
    q0 = scenario.q0
    checker, checker_scene = collision_checker(scenario)
    dik = DifferentialInverseKinematicsSystem(
        recipe=recipe(scenario.diffik, checker_scene), task_frame=scoped_frame(
            scene, scene.robot.description.base_frame),
        collision_checker=checker, active_dof=DofMask(n, True), time_step=period,
        K_VX=scenario.diffik.k_vx,
        Vd_TG_limit=SpatialVelocity(np.full(6, DESIRED_VELOCITY_LIMIT)))
    controller = builder.AddNamedSystem("drake_diffik", DifferentialInverseKinematicsController(
        dik, planar_rotation_dof_indices=[]))

    plant_context = plant.CreateDefaultContext()
    plant.SetPositions(plant_context, q0)
    t = scenario.trajectory
    profile = TrapezoidalProfile(float(np.linalg.norm(t.displacement)), t.peak_speed,
                                 t.acceleration, t.start_time)
    tool = scene.robot.tool_frame
    target = builder.AddNamedSystem("tool_pose_target", ToolPoseTarget(
        scoped_frame(scene, tool), plant.GetFrameByName(tool, model).CalcPoseInWorld(
            plant_context), np.asarray(t.displacement, float), profile, 0.5 * period))
    nominal = builder.AddSystem(ConstantVectorSource(q0))
    builder.Connect(plant.get_state_output_port(model), controller.GetInputPort("estimated_state"))
    builder.Connect(target.get_output_port(), controller.GetInputPort("desired_poses"))
    builder.Connect(nominal.get_output_port(), controller.GetInputPort("nominal_posture"))

    command = builder.AddSystem(Multiplexer([n, n]))
    builder.Connect(controller.GetOutputPort("commanded_position"), command.get_input_port(0))
    builder.Connect(controller.GetOutputPort("commanded_velocity"), command.get_input_port(1))
    held = builder.AddNamedSystem("command_hold", ZeroOrderHold(period, 2 * n))
    previous = builder.AddNamedSystem("previous_command", ZeroOrderHold(period, 2 * n))
    builder.Connect(command.get_output_port(), held.get_input_port())
    builder.Connect(held.get_output_port(), previous.get_input_port())
    both = builder.AddSystem(Multiplexer([2 * n, 2 * n]))
    builder.Connect(held.get_output_port(), both.get_input_port(0))
    builder.Connect(previous.get_output_port(), both.get_input_port(1))
    zero, eye = np.zeros((n, n)), np.eye(n) / period
    acceleration = builder.AddNamedSystem(
        "reference_acceleration", MatrixGain(np.hstack([zero, eye, zero, -eye])))
    builder.Connect(both.get_output_port(), acceleration.get_input_port())

    gains = scenario.control.gains
    idc = builder.AddSystem(InverseDynamicsController(
        plant, np.full(n, gains.kp), np.zeros(n), np.full(n, gains.kv), True))
    torque_hold = builder.AddNamedSystem("zero_order_hold", ZeroOrderHold(period, n))
    builder.Connect(plant.get_state_output_port(model), idc.get_input_port_estimated_state())
    builder.Connect(held.get_output_port(), idc.get_input_port_desired_state())
    builder.Connect(acceleration.get_output_port(), idc.get_input_port_desired_acceleration())
    builder.Connect(idc.get_output_port_control(), torque_hold.get_input_port())
    builder.Connect(torque_hold.get_output_port(), plant.get_actuation_input_port(model))
    loggers = {
        "state": LogVectorOutput(plant.get_state_output_port(model), builder, scenario.log_period),
        "torque": LogVectorOutput(torque_hold.get_output_port(), builder, scenario.log_period),
        "command": LogVectorOutput(held.get_output_port(), builder, scenario.log_period),
    }
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene.scene_graph, meshcat)
    return PeerDiagram(builder.Build(), scene, controller, (held, previous), loggers, target, q0)


def _simulate(scenario: Scenario, meshcat: Meshcat | None,
              progress: Callable[[float, float], None] | None) -> TimeSeries:
    peer = build_peer_diagram(scenario, meshcat)
    plant, n = peer.scene.plant, peer.scene.plant.num_positions()
    simulator = Simulator(peer.diagram)
    ApplySimulatorConfig(simulator_config(scenario), simulator)
    root = simulator.get_mutable_context()
    plant.SetPositions(plant.GetMyContextFromRoot(root), peer.q0)
    peer.controller.set_initial_position(peer.controller.GetMyMutableContextFromRoot(root),
                                         peer.q0)
    at_rest = np.concatenate([peer.q0, np.zeros(n)])
    for hold in peer.holds:  # a ZOH starts at zero: the IDC would pull towards q = 0
        hold.SetVectorState(hold.GetMyMutableContextFromRoot(root), at_rest)
    outcome = {"status": "ok", "message": ""}
    if progress is not None:
        simulator.set_monitor(lambda context: progress(context.get_time(), scenario.duration)
                              or EventStatus.DidNothing())
    start = time.perf_counter()
    try:
        simulator.AdvanceTo(scenario.duration)
    except KeyboardInterrupt:
        outcome.update(status="interrupted", message=f"interrupted at t = {root.get_time():.4f} s")
    except Exception as error:  # noqa: BLE001 - a failure inside a block ends the run
        message = " ".join(f"{type(error).__name__}: {error}".split())[:300]
        outcome.update(status="failed", message=f"{message} at t = {root.get_time():.4f} s")
    wall = time.perf_counter() - start
    logs = {key: logger.FindLog(root) for key, logger in peer.loggers.items()}
    count = min(log.num_samples() for log in logs.values())
    times = logs["state"].sample_times()[:count]
    state = logs["state"].data()[:, :count].T
    frozen = _frozen(times, logs["command"].data()[n:, :count].T, peer.target.profile)
    if frozen and outcome["status"] == "ok":
        outcome.update(status="frozen", message=frozen)
    zeros = np.zeros((count, n))
    return TimeSeries(
        t=times, q=state[:, :n], qdot=state[:, n:], torque=logs["torque"].data()[:, :count].T,
        null_space_error=zeros, damping=np.zeros(count), g=zeros, safety=np.zeros((count, 0)),
        **_replay(peer, scenario, times, state), objective_gain=0.0,
        status=outcome["status"], message=outcome["message"], wall_time_s=wall,
    )


def _frozen(times: np.ndarray, velocity: np.ndarray, profile: TrapezoidalProfile) -> str:
    """"" if the command never froze during the motion, else what happened."""
    moving = (times > profile.start_time) & (times < profile.start_time + profile.duration)
    stuck = moving & ~velocity.any(axis=1)
    if not stuck.any():
        return ""
    dt = float(np.median(np.diff(times))) if times.size > 1 else 0.0
    return (f"QP infeasible: zero commanded velocity for {stuck.sum() * dt:.3f} s of the motion, "
            f"first at t = {times[stuck][0]:.4f} s")


def _replay(peer: PeerDiagram, scenario: Scenario, times: np.ndarray,
            state: np.ndarray) -> dict[str, np.ndarray | list[str]]:
    """The logged states through the package's critical points and tool kinematics: the
    TimeSeries fields of the tip, the task and the (link, obstacle) pairs."""
    scene = peer.scene
    plant, n = scene.plant, scene.plant.num_positions()
    table = PairTable.all_pairs([scene.capsules[link] for link in scenario.avoidance.links],
                                scene.obstacles)
    model = DistanceModel(scenario.avoidance.distance_model)
    context = peer.diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    query_port = scene.scene_graph.get_query_output_port()
    scene_graph_context = scene.scene_graph.GetMyContextFromRoot(context)
    chain = ChainKinematics(plant, plant.GetFrameByName(scene.robot.tool_frame, scene.model))
    pair_query = PairQuery(table)
    count, p = len(times), table.num_pairs
    tip = np.zeros((count, 3))
    distances, capsule = np.zeros((count, p)), np.zeros((count, p))
    points, directions = np.zeros((count, p, 3)), np.zeros((count, p, 3))
    for i, (q, qdot) in enumerate(zip(state[:, :n], state[:, n:], strict=True)):
        plant.SetPositions(plant_context, q)
        kinematics = chain(q, qdot)
        tip[i] = kinematics.tip
        if p:
            cp = compute_critical_points(
                table, pair_query(query_port.Eval(scene_graph_context)), kinematics, model)
            distances[i], capsule[i] = cp.distance, cp.capsule_distance
            points[i], directions[i] = cp.surface_point, cp.direction
    desired = np.array([peer.target.position(ti) for ti in times]).reshape(count, 3)
    return {
        "tip_position": tip, "x_desired": desired, "task_error": desired - tip,
        "distances": distances, "capsule_distances": capsule, "critical_points": points,
        "directions": directions,
        "obstacle_centres": np.array([table.obstacles[j].centre for j in table.obstacle_of_pair]
                                     ).reshape(p, 3),
        "pair_keys": table.keys,
        "pair_clearances": np.full(p, scenario.diffik.safety_distance),
    }
