"""The physical scene of a scenario: the LWA4 and its obstacles in plant + scene graph."""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import DiagramBuilder

from lwa4_drake.critical_points import ObstacleSphere
from lwa4_drake.obstacles import add_obstacles, keep_only_robot_obstacle_pairs
from lwa4_drake.robot import LinkCapsule, add_lwa4, link_capsules
from lwa4_drake.scenario import Scenario


@dataclass
class Scene:
    plant: MultibodyPlant
    scene_graph: SceneGraph
    model: ModelInstanceIndex
    obstacles: list[ObstacleSphere]
    capsules: dict[int, LinkCapsule]


def add_scene(builder: DiagramBuilder, scenario: Scenario) -> Scene:
    """A continuous (time_step = 0) plant with the arm and the scenario's obstacles."""
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    plant.set_name("lwa4_plant")
    return populate_scene(plant, scene_graph, scenario)


def populate_scene(plant: MultibodyPlant, scene_graph: SceneGraph, scenario: Scenario) -> Scene:
    """Add the arm and the obstacles to an empty plant, finalize it, filter the pairs."""
    model = add_lwa4(plant)
    obstacles = add_obstacles(plant, [(o.name, o.position, o.radius) for o in scenario.obstacles])
    plant.Finalize()
    capsules = link_capsules(plant, scene_graph.model_inspector(), model)
    keep_only_robot_obstacle_pairs(
        scene_graph, [c.geometry_id for c in capsules.values()], [o.geometry_id for o in obstacles]
    )
    return Scene(plant, scene_graph, model, obstacles, capsules)
