"""A robot's small description file: what its URDF cannot say (docs/guide/another_arm.md).

The URDF gives the chain, the joint limits and the inertia. The robot file beside it,
NAME.robot.yaml, gives the rest: the tool point (the spoon), the links that take part
in avoidance with their capsules, the initial posture and the name each link has in
the reports. A scenario's `robot:` names one (robot/arm.py). The two shipped files are
held to their URDFs and to robot/lwa4.py by tests/test_gen3_description.py.

    name: kinova_gen3
    urdf: kinova_gen3.urdf           # beside this file; its base is welded to the world
    base_frame: base_link
    tool: {frame: gen3_tool, body: bracelet_link, point: [0.0, 0.0, -0.061525]}
    q0_deg: [0.0, 15.0, 180.0, -130.0, 0.0, 55.0, 90.0]
    links:                           # base to tool; pair keys are "NAME/obstacle"
      - {name: shoulder, body: shoulder_link, radius: 0.06,
         start: [0.0, 0.0, 0.15643], end: [0.0, 0.0, -0.12838]}
      ...
    tool_link: wrist                 # the link that carries the tool (it may near the mouth)

A capsule is the segment start -> end (m, in its body's frame; start nearer the base)
swept by a sphere of its radius. A URDF whose links are meshes gains its capsules here;
one that has <collision> capsules (the two shipped) must agree with its file (tested).
Loaded with pydrake's yaml_load_typed, every key required.
"""

from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

SUFFIX = ".robot.yaml"


@dataclass
class ToolPoint:
    """The tool frame's name in the plant, the body it is fixed on and its origin there (m)."""

    frame: str = ""
    body: str = ""
    point: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class AvoidanceLink:
    """One link that takes part in avoidance: its report name and its capsule on `body`."""

    name: str = ""
    body: str = ""
    radius: float = 0.0
    start: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    end: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class RobotDescription:
    name: str = ""
    urdf: str = ""
    base_frame: str = ""
    tool: ToolPoint = field(default_factory=ToolPoint)
    q0_deg: list[float] = field(default_factory=list)
    links: list[AvoidanceLink] = field(default_factory=list)
    tool_link: str = ""


def shipped_robot_file(name: str) -> Path:
    """The shipped robot file NAME.robot.yaml (lwa4, kinova_gen3)."""
    return Path(str(files("lwa4_drake.robot.urdf").joinpath(f"{name}{SUFFIX}")))


def load_robot_description(path: Path) -> RobotDescription:
    """The robot file at `path`, every key given (ValueError, RuntimeError from pydrake if not)."""
    return yaml_load_typed(schema=RobotDescription, filename=str(path),
                           allow_schema_with_no_yaml=False)


def urdf_of(path: Path, description: RobotDescription) -> Path:
    """The URDF that the robot file at `path` names (beside it)."""
    return Path(path).parent / description.urdf


def add_described_robot(plant: MultibodyPlant, path: Path, owned_collision_geometry: bool = True
                        ) -> tuple[RobotDescription, ModelInstanceIndex]:
    """Parse the URDF of the robot file at `path` into `plant`, its base welded to the world
    origin (the plant is not finalized); without `owned_collision_geometry` the URDF's
    <collision> elements are left out (robot/arm.py registers the file's capsules)."""
    description = load_robot_description(path)
    root = ElementTree.parse(urdf_of(path, description)).getroot()
    if not owned_collision_geometry:
        for link in root.iter("link"):
            for collision in link.findall("collision"):
                link.remove(collision)
    (model,) = Parser(plant).AddModelsFromString(ElementTree.tostring(root, "unicode"), "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(description.base_frame, model))
    return description, model


def check_description(description: RobotDescription, plant: MultibodyPlant,
                      model: ModelInstanceIndex) -> list[str]:
    """What in `description` does not fit the finalized `plant` (empty: it fits)."""
    problems = []
    names = [link.name for link in description.links]
    if len(description.q0_deg) != plant.num_positions(model):
        problems.append(f"q0_deg has {len(description.q0_deg)} angles for "
                        f"{plant.num_positions(model)} joints")
    if len(set(names)) != len(names):
        problems.append(f"link names repeat: {names}")
    if description.tool_link not in names:
        problems.append(f"tool_link {description.tool_link!r} is not among {names}")
    for body in [description.tool.body] + [link.body for link in description.links]:
        if not plant.HasBodyNamed(body, model):
            problems.append(f"no body {body!r}")
    if not plant.HasFrameNamed(description.tool.frame, model):
        problems.append(f"no frame {description.tool.frame!r}")
    for link in description.links:
        if not link.radius > 0:
            problems.append(f"{link.name}: radius {link.radius} is not > 0")
        if len(link.start) != 3 or len(link.end) != 3:
            problems.append(f"{link.name}: start and end are points (3 numbers each)")
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    q0 = np.radians(description.q0_deg)
    if q0.size == lower.size and not ((lower <= q0) & (q0 <= upper)).all():
        problems.append("q0_deg is outside the joints' position limits")
    return problems


@dataclass(frozen=True)
class UrdfCapsule:
    """A <collision> capsule of a URDF link: its axis start -> end in the link's frame."""

    body: str
    name: str
    radius: float
    start: np.ndarray
    end: np.ndarray


def urdf_capsules(urdf: Path) -> dict[str, UrdfCapsule]:
    """Every <collision> capsule of the URDF, keyed by its collision name, its axis from the
    <origin> (xyz, rpy: the capsule's own axis is its z) in its link's frame."""
    capsules = {}
    for link in ElementTree.parse(urdf).getroot().iter("link"):
        for collision in link.iter("collision"):
            shape = collision.find("geometry/capsule")
            if shape is None:
                continue
            origin = collision.find("origin")
            xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()] if origin is not None \
                else [0.0, 0.0, 0.0]
            rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()] if origin is not None \
                else [0.0, 0.0, 0.0]
            X = RigidTransform(RollPitchYaw(rpy), xyz)
            half = 0.5 * float(shape.get("length"))
            capsules[collision.get("name")] = UrdfCapsule(
                link.get("name"), collision.get("name"), float(shape.get("radius")),
                X @ np.array([0.0, 0.0, -half]), X @ np.array([0.0, 0.0, half]))
    return capsules
