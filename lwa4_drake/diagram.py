"""Scenario -> the wired Drake diagram (plant + scene graph + blocks + loggers).

    TrajectorySource ──x_d, ẋ_d, ẍ_d──► TaskSpaceController ──τ──► ZOH ──► plant
    plant ──state──► ChainKinematicsSystem ──J, J̇, screws──► controller, objective
    plant ──state──► TaskSpaceController (M, N)
    scene graph ──query──► NullSpaceObjective ──g, ġ──► TaskSpaceController

The controller's torque is sampled and held every control period, as a digital
controller would (the paper: 10 ms; our default: 1 ms); the plant is
continuous (time_step = 0) and exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink, ZeroOrderHold

from lwa4_drake.critical_points import DistanceModel, PairTable
from lwa4_drake.kinematics import ChainKinematics
from lwa4_drake.objectives import DistanceWeight, Objective
from lwa4_drake.pseudo_inverse import Damping
from lwa4_drake.robot import TOOL_FRAME
from lwa4_drake.scenario import AXES, Scenario
from lwa4_drake.scene import add_scene
from lwa4_drake.systems.controller import (
    ControllerSettings,
    NonlinearTerms,
    NullSpaceLaw,
    TaskSpaceController,
)
from lwa4_drake.systems.chain_kinematics import ChainKinematicsSystem
from lwa4_drake.systems.objective import NullSpaceObjective
from lwa4_drake.systems.trajectory import LineTrajectory

#: Logged signals: name -> (system attribute, output port name); "plant" is the state.
LOGGED_OUTPUTS = {
    "torque": ("hold", None),
    "tip_position": ("controller", "tip_position"),
    "task_error": ("controller", "task_error"),
    "null_space_error": ("controller", "null_space_error"),
    "damping": ("controller", "pseudo_inverse_damping"),
    "x_desired": ("trajectory", "x_desired"),
    "g": ("objective", "g"),
    "distances": ("objective", "distances"),
    "capsule_distances": ("objective", "capsule_distances"),
    "critical_points": ("objective", "critical_points"),
    "directions": ("objective", "directions"),
}


@dataclass
class Handles:
    """The systems inside a built diagram, for setting up and reading a run."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    kinematics: ChainKinematicsSystem
    controller: TaskSpaceController
    objective: NullSpaceObjective
    trajectory: LineTrajectory
    hold: ZeroOrderHold
    pair_table: PairTable
    chain: ChainKinematics
    loggers: dict[str, VectorLogSink]
    q0: np.ndarray
    tip0: np.ndarray


def controller_settings(scenario: Scenario) -> ControllerSettings:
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
    )


def distance_weight(scenario: Scenario) -> DistanceWeight:
    a = scenario.avoidance
    return DistanceWeight(Objective(a.objective), a.decay_length, a.distance_floor)


def build_diagram(scenario: Scenario, meshcat: Meshcat | None = None) -> tuple[Diagram, Handles]:
    """Wire the scenario's diagram; `meshcat` adds a visualizer (for replays)."""
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    plant, scene_graph, model = scene.plant, scene.scene_graph, scene.model
    table = PairTable.all_pairs(
        [scene.capsules[link] for link in scenario.avoidance.links], scene.obstacles
    )
    chain = ChainKinematics(plant, plant.GetFrameByName(TOOL_FRAME, model))
    q0 = np.radians(scenario.q0_deg)
    plant_context = plant.CreateDefaultContext()
    plant.SetPositions(plant_context, q0)
    _, tip0, _ = chain.tool_kinematics(plant_context)

    t = scenario.trajectory
    trajectory = builder.AddNamedSystem(
        "trapezoidal_trajectory",
        LineTrajectory(tip0, t.displacement, t.peak_speed, t.acceleration, t.start_time),
    )
    kinematics = builder.AddNamedSystem("chain_kinematics", ChainKinematicsSystem(plant, chain))
    controller = builder.AddNamedSystem(
        "task_space_controller (11)",
        TaskSpaceController(plant, q0, controller_settings(scenario)),
    )
    objective = builder.AddNamedSystem(
        f"{scenario.avoidance.objective}_objective (17)",
        NullSpaceObjective(
            table, distance_weight(scenario),
            DistanceModel(scenario.avoidance.distance_model), scenario.avoidance.escape_velocity,
        ),
    )
    hold = builder.AddNamedSystem(
        "zero_order_hold", ZeroOrderHold(scenario.control.period, plant.num_actuators())
    )
    builder.Connect(plant.get_state_output_port(model), kinematics.state_port)
    builder.Connect(plant.get_state_output_port(model), controller.state_port)
    for consumer in (controller, objective):
        builder.Connect(kinematics.GetOutputPort("chain_kinematics"), consumer.kinematics_port)
    builder.Connect(scene_graph.get_query_output_port(), objective.query_port)
    for name in ("x_desired", "xdot_desired", "xddot_desired"):
        builder.Connect(trajectory.GetOutputPort(name), controller.GetInputPort(name))
    builder.Connect(objective.GetOutputPort("g"), controller.g_port)
    builder.Connect(objective.GetOutputPort("g_dot"), controller.g_dot_port)
    builder.Connect(controller.GetOutputPort("torque"), hold.get_input_port())
    builder.Connect(hold.get_output_port(), plant.get_actuation_input_port(model))

    systems = {"controller": controller, "objective": objective, "trajectory": trajectory,
               "hold": hold}
    loggers = {"state": LogVectorOutput(plant.get_state_output_port(model), builder,
                                        scenario.log_period)}
    for key, (system, port) in LOGGED_OUTPUTS.items():
        source = systems[system]
        output = source.get_output_port() if port is None else source.GetOutputPort(port)
        loggers[key] = LogVectorOutput(output, builder, scenario.log_period)
        loggers[key].set_name(f"log_{key}")
    loggers["state"].set_name("log_state")
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(scenario.name)
    return diagram, Handles(plant, scene_graph, kinematics, controller, objective, trajectory,
                            hold, table, chain, loggers, q0, tip0)
