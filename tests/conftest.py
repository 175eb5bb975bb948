"""Shared fixtures: a plant with the LWA4 (and optional obstacles) and its contexts."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from lwa4_drake.critical_points import PairTable
from lwa4_drake.kinematics import ChainKinematics
from lwa4_drake.obstacles import add_obstacles, keep_only_robot_obstacle_pairs
from lwa4_drake.robot import TOOL_FRAME, add_lwa4, link_capsules, tool_point_in_last_body

OB1 = (0.04, 0.0, 0.65)
OB2 = (0.14, 0.0, 0.32)


@dataclass
class Arm:
    diagram: object
    plant: object
    scene_graph: object
    model: object
    chain: ChainKinematics
    table: PairTable
    tool_point: np.ndarray

    def contexts(self, q, v=None):
        """(root, plant, scene graph) contexts at q, v."""
        root = self.diagram.CreateDefaultContext()
        plant_context = self.plant.GetMyContextFromRoot(root)
        self.plant.SetPositions(plant_context, q)
        if v is not None:
            self.plant.SetVelocities(plant_context, v)
        return root, plant_context, self.scene_graph.GetMyContextFromRoot(root)

    def query(self, q):
        root, _, sg_context = self.contexts(q)
        return root, self.scene_graph.get_query_output_port().Eval(sg_context)


def make_arm(obstacles=(("ob1", OB1, 0.0), ("ob2", OB2, 0.0)), links=(1, 2, 3, 4)) -> Arm:
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    model = add_lwa4(plant)
    spheres = add_obstacles(plant, obstacles)
    plant.Finalize()
    capsules = link_capsules(plant, scene_graph.model_inspector(), model)
    keep_only_robot_obstacle_pairs(
        scene_graph, [c.geometry_id for c in capsules.values()], [s.geometry_id for s in spheres]
    )
    diagram = builder.Build()
    chain = ChainKinematics(plant, plant.GetFrameByName(TOOL_FRAME, model))
    table = PairTable.all_pairs([capsules[link] for link in links], spheres)
    return Arm(diagram, plant, scene_graph, model, chain, table,
               tool_point_in_last_body(plant, model))


@pytest.fixture(scope="session")
def arm() -> Arm:
    return make_arm()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)


def random_configuration(rng: np.random.Generator, arm: Arm) -> np.ndarray:
    lower = arm.plant.GetPositionLowerLimits()
    upper = arm.plant.GetPositionUpperLimits()
    return rng.uniform(lower, upper)


@dataclass
class ObjectiveRig:
    """A plant, scene graph and NullSpaceObjective block, evaluated at chosen states."""

    arm: Arm
    block: object

    def evaluate(self, q, v=None, gain=1.0):
        root, _, _ = self.arm.contexts(q, v if v is not None else np.zeros(7))
        context = self.block.GetMyContextFromRoot(root)
        self.block.set_gain(context, gain)
        return self.block.result(context)


def make_objective_rig(objective="exponential", model="capsule", obstacles=None, links=(1, 2, 3, 4),
                       decay_length=1.0, floor=1e-3) -> ObjectiveRig:
    from lwa4_drake.critical_points import DistanceModel
    from lwa4_drake.objectives import DistanceWeight, Objective
    from lwa4_drake.systems.objective import NullSpaceObjective

    obstacles = (("ob1", OB1, 0.0), ("ob2", OB2, 0.0)) if obstacles is None else obstacles
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    model_instance = add_lwa4(plant)
    spheres = add_obstacles(plant, obstacles)
    plant.Finalize()
    capsules = link_capsules(plant, scene_graph.model_inspector(), model_instance)
    keep_only_robot_obstacle_pairs(
        scene_graph, [c.geometry_id for c in capsules.values()], [s.geometry_id for s in spheres]
    )
    chain = ChainKinematics(plant, plant.GetFrameByName(TOOL_FRAME, model_instance))
    table = PairTable.all_pairs([capsules[link] for link in links], spheres)
    block = builder.AddSystem(NullSpaceObjective(
        plant, chain, table, DistanceWeight(Objective(objective), decay_length, floor),
        DistanceModel(model), 1.0))
    builder.Connect(plant.get_state_output_port(model_instance), block.state_port)
    builder.Connect(scene_graph.get_query_output_port(), block.query_port)
    diagram = builder.Build()
    arm = Arm(diagram, plant, scene_graph, model_instance, chain, table,
              tool_point_in_last_body(plant, model_instance))
    return ObjectiveRig(arm, block)
