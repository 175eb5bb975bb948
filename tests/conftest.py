"""Shared fixtures: the LWA4 scene (with optional obstacles), its contexts, an objective rig."""

from __future__ import annotations

from lwa4_drake.common.threads import one_blas_thread

one_blas_thread()  # before numpy loads: the numbers of `lwa4-sim` and of the campaigns' workers

from dataclasses import dataclass

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from lwa4_drake.control.objective.system import NullSpaceObjective
from lwa4_drake.control.objective.weights import DistanceWeight, Objective
from lwa4_drake.geometry.critical_points import DistanceModel, PairTable
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.robot.lwa4 import TOOL_FRAME, tool_point_in_last_body
from lwa4_drake.simulation.scenario import scenario_from_document
from lwa4_drake.simulation.scene import add_scene

OB1 = (0.04, 0.0, 0.65)
OB2 = (0.14, 0.0, 0.32)
TWO_OBSTACLES = (("ob1", OB1, 0.0), ("ob2", OB2, 0.0))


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


def build_arm(obstacles=TWO_OBSTACLES, links=(1, 2, 3, 4), add_blocks=None) -> Arm:
    """The scene of a scenario with these (name, centre, radius) obstacles; `add_blocks`
    (builder, plant, scene_graph, chain, table) may add systems before the build."""
    scenario = scenario_from_document(
        {"obstacles": [{"name": n, "position": [float(x) for x in c], "radius": float(r)}
                       for n, c, r in obstacles]},
        "fixture")
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    plant = scene.plant
    chain = ChainKinematics(plant, plant.GetFrameByName(TOOL_FRAME, scene.model))
    table = PairTable.all_pairs([scene.capsules[link] for link in links], scene.obstacles)
    if add_blocks is not None:
        add_blocks(builder, scene, chain, table)
    return Arm(builder.Build(), plant, scene.scene_graph, scene.model, chain, table,
               tool_point_in_last_body(plant, scene.model))


@pytest.fixture(scope="session")
def arm() -> Arm:
    return build_arm()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)


def random_configuration(rng: np.random.Generator, arm: Arm) -> np.ndarray:
    lower = arm.plant.GetPositionLowerLimits()
    upper = arm.plant.GetPositionUpperLimits()
    return rng.uniform(lower, upper)


@dataclass
class ObjectiveRig:
    """A scene and a NullSpaceObjective block, evaluated at chosen states."""

    arm: Arm
    block: NullSpaceObjective

    def evaluate(self, q, v=None, gain=1.0):
        root, _, _ = self.arm.contexts(q, v if v is not None else np.zeros(7))
        context = self.block.GetMyContextFromRoot(root)
        self.block.set_gain(context, gain)
        return self.block.result(context)


def make_objective_rig(objective="exponential", model="capsule", obstacles=TWO_OBSTACLES,
                       links=(1, 2, 3, 4), decay_length=1.0, floor=1e-3) -> ObjectiveRig:
    blocks = {}

    def add_objective(builder, scene, chain, table):
        block = builder.AddSystem(NullSpaceObjective(
            chain, table, DistanceWeight(Objective(objective), decay_length, floor),
            DistanceModel(model), 1.0, with_clearance=True))
        builder.Connect(scene.plant.get_state_output_port(scene.model), block.state_port)
        builder.Connect(scene.scene_graph.get_query_output_port(), block.query_port)
        blocks["objective"] = block

    arm = build_arm(obstacles, links, add_objective)
    return ObjectiveRig(arm, blocks["objective"])


@dataclass
class FilterRig:
    """A lone SafetyFilter block for one pair, its context, and the plant's model at q0."""

    block: object
    context: object
    plant: object
    q: np.ndarray
    M: np.ndarray
    J: np.ndarray


def make_filter_rig(scenario) -> FilterRig:
    """The SafetyFilter that `scenario` builds for a single pair, its context with the model
    port fixed at the scenario's q0 and zero speeds (the other inputs are the test's)."""
    from lwa4_drake.control.law.system import model_vector
    from lwa4_drake.control.safety.system import SafetyFilter
    from lwa4_drake.simulation.diagram import controller_settings, safety_settings

    plant = add_scene(DiagramBuilder(), scenario).plant
    n = plant.num_velocities()
    block = SafetyFilter(n, 1, controller_settings(scenario), safety_settings(scenario, plant))
    context = block.CreateDefaultContext()
    q = scenario.q0
    scratch = plant.CreateDefaultContext()
    plant.SetPositions(scratch, q)
    M = plant.CalcMassMatrix(scratch)
    J = ChainKinematics(plant, plant.GetFrameByName(TOOL_FRAME))(q, np.zeros(n)).J
    block.model_port.FixValue(context, model_vector(M, np.zeros(n), J))
    return FilterRig(block, context, plant, q, M, J)
