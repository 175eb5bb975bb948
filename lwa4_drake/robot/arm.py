"""The arm a scenario names: its robot file, its plant alone, its link capsules
(docs/guide/another_arm.md).

`robot:` is a shipped robot's name (`lwa4`, `kinova_gen3`: urdf/NAME.robot.yaml) or the
path of a NAME.robot.yaml beside its URDF (robot/description.py gives the format). A
Robot is loaded and checked against its own plant once per file.

In a simulation the link capsules are the robot file's, registered in SceneGraph directly
on the plant's body frames (the plant owns no collision geometry: robot/lwa4.py says why);
a plant that owns its geometry has the URDF's <collision> capsules, which the shipped
files restate (tests/test_gen3_description.py). Each capsule must lie along its body's z
axis (the compiled critical points take its axis as z0 -> z1 along z_b).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache, cached_property
from importlib.resources import files
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    Capsule,
    GeometryId,
    GeometryInstance,
    ProximityProperties,
    Role,
    SceneGraph,
    SceneGraphInspector,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, RevoluteJoint

from lwa4_drake.common.errors import one_line
from lwa4_drake.robot.description import (
    SUFFIX,
    AvoidanceLink,
    RobotDescription,
    add_described_robot,
    check_description,
    load_robot_description,
    shipped_robot_file,
)


def shipped_robots() -> list[str]:
    """The names of the shipped robot files."""
    return sorted(Path(str(entry)).name.removesuffix(SUFFIX)
                  for entry in files("lwa4_drake.robot.urdf").iterdir()
                  if str(entry).endswith(SUFFIX))


@dataclass(frozen=True)
class LinkCapsule:
    """One avoided link: a capsule whose axis is the segment z0 -> z1 along its body's z
    axis (in the body's frame).

    `number` is its place in the robot file's links (1 = nearest the base; the LWA4's paper
    link); the joints 1..`joint_count` move it.
    """

    number: int
    name: str
    joint_count: int
    geometry_id: GeometryId
    radius: float
    z0: float
    z1: float

    @property
    def length(self) -> float:
        return abs(self.z1 - self.z0)


class Robot:
    """A robot file and what its plant says: the tool, the avoided links, q0 (rad)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.description: RobotDescription = load_robot_description(path)

    @property
    def name(self) -> str:
        return self.description.name

    @property
    def tool_frame(self) -> str:
        return self.description.tool.frame

    @property
    def tool_link(self) -> str:
        return self.description.tool_link

    @property
    def links(self) -> list[AvoidanceLink]:
        return self.description.links

    @property
    def q0(self) -> np.ndarray:
        return np.radians(self.description.q0_deg)

    def add_to(self, plant: MultibodyPlant, owned_collision_geometry: bool = True
               ) -> ModelInstanceIndex:
        """Parse the arm into `plant`, its base welded to the world origin."""
        return add_described_robot(plant, self.path, owned_collision_geometry)[1]

    @cached_property
    def _alone(self) -> tuple[MultibodyPlant, ModelInstanceIndex]:
        plant = MultibodyPlant(0.0)
        model = self.add_to(plant)
        plant.Finalize()
        return plant, model

    @property
    def plant(self) -> MultibodyPlant:
        """The arm alone in a continuous plant of its own, finalized (for model queries
        outside a diagram: limits, M and gravity along a logged run)."""
        return self._alone[0]

    @cached_property
    def joint_counts(self) -> dict[str, int]:
        """Each avoided link's number of moving joints: its body's place in the chain."""
        plant, model = self._alone
        place = {plant.get_joint(index).child_body().name(): k for k, index in enumerate(
            (i for i in plant.GetJointIndices(model)
             if isinstance(plant.get_joint(i), RevoluteJoint)), 1)}
        return {link.name: place[link.body] for link in self.links if link.body in place}

    @property
    def joint_names(self) -> list[str]:
        """The names of the plant's joints, in the order of its positions."""
        plant, model = self._alone
        joints = [plant.get_joint(index) for index in plant.GetJointIndices(model)]
        return [joint.name() for joint in sorted(joints, key=lambda j: j.position_start())
                if joint.num_positions() > 0]

    def problems(self) -> list[str]:
        """What in the robot file does not fit its plant or the package (empty: it fits)."""
        found = check_description(self.description, *self._alone)
        found += [f"{link.name}: no joint of the chain moves its body {link.body!r}"
                  for link in self.links if link.name not in self.joint_counts and not found]
        for link in self.links:
            if len(link.start) == 3 == len(link.end) and any(
                    link.start[:2] + link.end[:2]):
                found.append(f"{link.name}: the capsule must lie along its body's z axis "
                             "(start and end with x = y = 0)")
        return found


@cache
def load_robot(path: Path) -> Robot:
    """The robot file at `path`, checked (ValueError, one line, if it does not fit)."""
    try:
        arm = Robot(path)
        problems = arm.problems()
    except Exception as error:  # noqa: BLE001  (pydrake's YAML and URDF readers)
        raise ValueError(f"{path}: {one_line(error)}") from None
    if problems:
        raise ValueError(f"{path}: {problems[0]}")
    return arm


def robot(name_or_path: str) -> Robot:
    """A shipped robot's name or the path of a NAME.robot.yaml (ValueError if neither)."""
    if name_or_path in shipped_robots():
        return load_robot(shipped_robot_file(name_or_path))
    path = Path(name_or_path)
    if not name_or_path.endswith(SUFFIX) or not path.is_file():
        raise ValueError(f"{name_or_path!r} is neither a shipped robot "
                         f"({', '.join(shipped_robots())}) nor a file NAME{SUFFIX}")
    return load_robot(path.resolve())


def register_link_capsules(plant: MultibodyPlant, scene_graph: SceneGraph,
                           model: ModelInstanceIndex, arm: Robot) -> None:
    """Register the robot file's capsules in `scene_graph` directly, on the plant's body
    frames under the plant's source (the plant does not own them)."""
    for link in arm.links:
        z0, z1 = link.start[2], link.end[2]
        instance = GeometryInstance(RigidTransform([0.0, 0.0, (z0 + z1) / 2]),
                                    Capsule(link.radius, abs(z1 - z0)),
                                    f"{link.body}_{link.name}")
        instance.set_proximity_properties(ProximityProperties())
        frame = plant.GetBodyFrameIdOrThrow(plant.GetBodyByName(link.body, model).index())
        scene_graph.RegisterGeometry(plant.get_source_id(), frame, instance)


def link_capsules(plant: MultibodyPlant, inspector: SceneGraphInspector,
                  model: ModelInstanceIndex, arm: Robot) -> dict[int, LinkCapsule]:
    """The proximity capsule on each avoided link's body (plant-owned or registered
    directly), keyed by its number."""
    capsules = {}
    for number, link in enumerate(arm.links, 1):
        body = plant.GetBodyByName(link.body, model)
        (geometry_id,) = inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(body.index()),
                                                 Role.kProximity)
        shape, pose = inspector.GetShape(geometry_id), inspector.GetPoseInFrame(geometry_id)
        centre = pose.translation()
        if not isinstance(shape, Capsule):
            raise ValueError(f"{link.name}: expected a capsule")
        if not np.array_equal(pose.rotation().matrix(), np.eye(3)) or centre[0] or centre[1]:
            raise ValueError(f"{link.name}: the capsule must lie along its body's z axis")
        half = 0.5 * shape.length()
        capsules[number] = LinkCapsule(number, link.name, arm.joint_counts[link.name],
                                       geometry_id, shape.radius(), centre[2] - half,
                                       centre[2] + half)
    return capsules
