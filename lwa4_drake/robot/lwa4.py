"""The Schunk LWA4 in a MultibodyPlant: loading, names, paper link numbers.

The paper numbers the arm's links along the chain; its "link two" is the
shoulder->elbow segment (Section 6.1). Here each paper link is one capsule of
the URDF's collision model (SPEC §1):

    paper link 1: base -> shoulder   (body arm_1_link)
    paper link 2: shoulder -> elbow  (body arm_3_link)
    paper link 3: elbow -> wrist     (body arm_5_link)
    paper link 4: wrist -> flange    (body arm_7_link)

The capsules are the URDF's <collision> elements, restated in lwa4.robot.yaml
(robot/arm.py). In a simulation the file's are registered in SceneGraph directly,
on the plant's body frames, not through the plant (`owned_collision_geometry=False`):
a MultibodyPlant that owns collision geometry asks SceneGraph for every penetrating
pair and throws on one it does not own (drake#22164: "It is supposed to throw"), such
as a body part of the person posed by another geometry source. The plant then
computes no contact at all, which is the paper's model ("there is no collision model
in the simulation"); the distance queries see the same capsules. Drake's
CollisionChecker (the DiffIK peer) needs plant-owned geometry and loads the URDF as
it is.
"""

from __future__ import annotations

from functools import cache
from importlib.resources import files
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from lwa4_drake.robot.arm import robot
from lwa4_drake.robot.limits import JointLimits, joint_limits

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
    """Parse the LWA4 into `plant` and weld its base to the world origin (robot/arm.py)."""
    return robot("lwa4").add_to(plant, owned_collision_geometry)


def arm_plant() -> MultibodyPlant:
    """The LWA4 alone in a continuous plant of its own, finalized, built once (for model
    queries outside a diagram: limits, M and gravity along a logged run)."""
    return robot("lwa4").plant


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
