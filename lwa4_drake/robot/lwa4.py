"""The Schunk LWA4 in a MultibodyPlant: loading, names, paper link numbers.

The paper numbers the arm's links along the chain; its "link two" is the
shoulder->elbow segment (Section 6.1). Here each paper link is one capsule of
the URDF's collision model (SPEC §1):

    paper link 1: base -> shoulder   (body arm_1_link)
    paper link 2: shoulder -> elbow  (body arm_3_link)
    paper link 3: elbow -> wrist     (body arm_5_link)
    paper link 4: wrist -> flange    (body arm_7_link)

The capsules are the URDF's <collision> elements. In a simulation they are
registered in SceneGraph directly, on the plant's body frames, not through the
plant (`owned_collision_geometry=False`): a MultibodyPlant that owns collision
geometry asks SceneGraph for every penetrating pair and throws on one it does
not own (drake#22164: "It is supposed to throw"), such as a body part of the
person posed by another geometry source. The plant then computes no contact
at all, which is the paper's model ("there is no collision model in the
simulation"); the distance queries see the same capsules. Drake's
CollisionChecker (the DiffIK peer) needs plant-owned geometry and loads the
URDF as it is.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from functools import cache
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
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

NUM_JOINTS = 7
JOINT_NAMES = tuple(f"arm_{k}_joint" for k in range(1, NUM_JOINTS + 1))
BODY_NAMES = tuple(f"arm_{k}_link" for k in range(1, NUM_JOINTS + 1))
BASE_FRAME = "base_link"
TOOL_FRAME = "lwa4_tool"
#: The paper's link number -> the body (arm_k_link, k = 1..7) that carries its capsule.
PAPER_LINK_BODY = {1: 1, 2: 3, 3: 5, 4: 7}
#: The paper link that carries the tool (the spoon).
TOOL_LINK = 4
#: Initial configuration of Section 6 (degrees).
Q0_DEG = (0.0, -25.0, 0.0, -35.0, 0.0, -10.0, 0.0)


def urdf_path() -> Path:
    """The shipped URDF, found through the installed package (works non-editable)."""
    return Path(str(files("lwa4_drake.robot.urdf").joinpath("lwa4.urdf")))


def add_lwa4(plant: MultibodyPlant, owned_collision_geometry: bool = True) -> ModelInstanceIndex:
    """Parse the LWA4 into `plant` and weld its base to the world origin; without
    `owned_collision_geometry` the URDF's <collision> elements are left out (see the module
    docstring and register_link_capsules)."""
    text = urdf_path().read_text()
    if not owned_collision_geometry:
        text = re.sub(r"<collision\b.*?</collision>", "", text, flags=re.S)
    (model,) = Parser(plant).AddModelsFromString(text, "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(BASE_FRAME, model))
    return model


@dataclass(frozen=True)
class LinkCapsule:
    """One paper link: a capsule whose axis is the segment z0 -> z1 along its body's z axis
    (in the body's frame; z0 nearer the base).

    `joint_count` is k of arm_k_link: the joints 1..k move this link.
    """

    paper_link: int
    joint_count: int
    geometry_id: GeometryId
    radius: float
    z0: float
    z1: float

    @property
    def length(self) -> float:
        return abs(self.z1 - self.z0)


def register_link_capsules(plant: MultibodyPlant, scene_graph: SceneGraph,
                           model: ModelInstanceIndex) -> None:
    """Register the URDF's collision capsules of the paper links in `scene_graph` directly, on
    the plant's body frames under the plant's source (the plant does not own them)."""
    links = {link.get("name"): link for link in ElementTree.parse(urdf_path()).getroot()
             .iter("link")}
    for k in PAPER_LINK_BODY.values():
        name = BODY_NAMES[k - 1]
        collision = links[name].find("collision")
        origin = collision.find("origin")
        xyz = [float(v) for v in origin.get("xyz").split()] if origin is not None else [0, 0, 0]
        if origin is not None and any(float(v) for v in origin.get("rpy", "0 0 0").split()):
            raise ValueError(f"{name}: a collision capsule must lie along the link's z axis "
                             "(LinkCapsule): its <origin rpy> must be zero")
        capsule = collision.find("geometry/capsule")
        shape = Capsule(float(capsule.get("radius")), float(capsule.get("length")))
        instance = GeometryInstance(RigidTransform(xyz), shape, f"{name}_{collision.get('name')}")
        instance.set_proximity_properties(ProximityProperties())
        frame = plant.GetBodyFrameIdOrThrow(plant.GetBodyByName(name, model).index())
        scene_graph.RegisterGeometry(plant.get_source_id(), frame, instance)


def link_capsules(
    plant: MultibodyPlant, inspector: SceneGraphInspector, model: ModelInstanceIndex
) -> dict[int, LinkCapsule]:
    """The proximity capsule of every paper link (plant-owned or registered directly), keyed by
    paper link number."""
    capsules = {}
    for link, k in PAPER_LINK_BODY.items():
        body = plant.GetBodyByName(BODY_NAMES[k - 1], model)
        (geometry_id,) = inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(body.index()),
                                                 Role.kProximity)
        shape = inspector.GetShape(geometry_id)
        if not isinstance(shape, Capsule):
            raise ValueError(f"collision geometry of paper link {link} is not a capsule")
        centre, half = inspector.GetPoseInFrame(geometry_id).translation(), 0.5 * shape.length()
        capsules[link] = LinkCapsule(
            paper_link=link,
            joint_count=k,
            geometry_id=geometry_id,
            radius=shape.radius(),
            z0=centre[2] - half,
            z1=centre[2] + half,
        )
    return capsules


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits as loaded from the URDF (rad, rad/s, N·m)."""

    position_lower: np.ndarray
    position_upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


def joint_limits(plant: MultibodyPlant) -> JointLimits:
    return JointLimits(
        position_lower=plant.GetPositionLowerLimits(),
        position_upper=plant.GetPositionUpperLimits(),
        velocity=plant.GetVelocityUpperLimits(),
        effort=plant.GetEffortUpperLimits(),
    )


@cache
def arm_plant() -> MultibodyPlant:
    """The LWA4 alone in a continuous plant of its own, finalized, built once (for model
    queries outside a diagram: limits, M and gravity along a logged run)."""
    plant = MultibodyPlant(0.0)
    add_lwa4(plant)
    plant.Finalize()
    return plant


@cache
def default_joint_limits() -> JointLimits:
    """The URDF's limits, from arm_plant()."""
    return joint_limits(arm_plant())


def q0() -> np.ndarray:
    """Initial configuration of Section 6, in radians."""
    return np.radians(Q0_DEG)


def tool_point_in_last_body(plant: MultibodyPlant, model: ModelInstanceIndex) -> np.ndarray:
    """Position of the tool frame in arm_7_link (the flange point, SPEC §1)."""
    context = plant.CreateDefaultContext()
    X_7T = plant.CalcRelativeTransform(
        context, plant.GetFrameByName(BODY_NAMES[-1], model), plant.GetFrameByName(TOOL_FRAME, model)
    )
    return X_7T.translation()
