"""The physical scene of a scenario: the arm, its obstacles and the person, in plant + scene graph.

In a simulation the plant owns no collision geometry (robot/lwa4.py says why): the
robot file's link capsules are registered on its body frames directly, the obstacle spheres
are anchored, and the person's body parts belong to the PersonMotion block,
which poses them. Drake's CollisionChecker (the DiffIK peer) needs plant-owned
geometry: `populate_scene(..., plant_owns_geometry=True)`.

A controller in a process of its own (hardware/) holds a model of the same scene: the
plant is not simulated but posed from the measured state by Drake's
MultibodyPositionToGeometryPose, and the person from the tracked skeleton
(`add_model_scene`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from lwa4_drake.geometry.critical_points import Obstacle
from lwa4_drake.geometry.obstacles import (
    add_obstacles,
    keep_only_robot_obstacle_pairs,
    register_obstacles,
)
from lwa4_drake.person.motion_source import PersonMotion, person_motion
from lwa4_drake.robot.arm import (
    LinkCapsule,
    Robot,
    link_capsules,
    register_link_capsules,
)
from lwa4_drake.simulation.scenario import Scenario


@dataclass
class Scene:
    plant: MultibodyPlant
    scene_graph: SceneGraph
    model: ModelInstanceIndex
    obstacles: list[Obstacle]  # the static spheres, then the body parts that are avoided
    capsules: dict[int, LinkCapsule]  # by the link's number in the robot file
    robot: Robot
    person: PersonMotion | None = None


def add_scene(builder: DiagramBuilder, scenario: Scenario) -> Scene:
    """A continuous (time_step = 0) plant with the arm, the scenario's obstacles and, if it has
    one, the person with the block that moves them."""
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    plant.set_name(f"{scenario.arm.name}_plant")
    person = None
    if scenario.person.enabled:
        person = builder.AddNamedSystem("person_motion", person_motion(scene_graph,
                                                                        scenario.person))
        builder.Connect(person.GetOutputPort("geometry_pose"),
                        scene_graph.get_source_pose_port(person.source_id))
    scene = populate_scene(plant, scene_graph, scenario, plant_owns_geometry=False,
                           moving=person.obstacles if person else ())
    scene.person = person
    if person is not None and person.bite is not None:  # he looks where the spoon is
        tool = plant.GetFrameByName(scene.robot.tool_frame, scene.model)
        person.set_tool(int(tool.body().index()), tool.GetFixedPoseInBodyFrame().translation())
        builder.Connect(plant.get_body_poses_output_port(), person.GetInputPort("body_poses"))
    return scene


def add_model_scene(builder: DiagramBuilder, scenario: Scenario, state: OutputPort,
                    skeleton: OutputPort | None) -> Scene:
    """The controller's model of the scene: the arm posed at `state` [q; q̇] (the plant
    itself is not in the diagram), the obstacles, and the person posed by `skeleton`
    [θ, θ̇, θ̈] (with a person)."""
    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    plant = MultibodyPlant(time_step=0.0)
    plant.set_name(f"{scenario.arm.name}_model")
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    person = None
    if scenario.person.enabled:
        person = builder.AddNamedSystem("tracked_person", person_motion(
            scene_graph, scenario.person, tracked=True))
        builder.Connect(person.GetOutputPort("geometry_pose"),
                        scene_graph.get_source_pose_port(person.source_id))
        builder.Connect(skeleton, person.GetInputPort("skeleton"))
    scene = populate_scene(plant, scene_graph, scenario, plant_owns_geometry=False,
                           moving=person.obstacles if person else ())
    scene.person = person
    posed = builder.AddNamedSystem("measured_arm_pose", MultibodyPositionToGeometryPose(
        plant, input_multibody_state=True))
    builder.Connect(state, posed.get_input_port())
    builder.Connect(posed.get_output_port(), scene_graph.get_source_pose_port(
        plant.get_source_id()))
    return scene


def populate_scene(plant: MultibodyPlant, scene_graph: SceneGraph, scenario: Scenario,
                   plant_owns_geometry: bool = True, moving: Sequence[Obstacle] = ()) -> Scene:
    """Add the scenario's arm and the obstacles to an empty plant, finalize it, filter the
    pairs (the `moving` obstacles, already registered, are filtered with the rest)."""
    arm = scenario.arm
    model = arm.add_to(plant, owned_collision_geometry=plant_owns_geometry)
    specs = [(o.name, o.position, o.radius) for o in scenario.obstacles]
    obstacles = add_obstacles(plant, specs) if plant_owns_geometry else []
    plant.Finalize()
    if not plant_owns_geometry:
        register_link_capsules(plant, scene_graph, model, arm)
        obstacles = register_obstacles(scene_graph, specs)
    obstacles += list(moving)
    capsules = link_capsules(plant, scene_graph.model_inspector(), model, arm)
    keep_only_robot_obstacle_pairs(
        scene_graph, [c.geometry_id for c in capsules.values()], [o.geometry_id for o in obstacles]
    )
    return Scene(plant, scene_graph, model, obstacles, capsules, arm)
