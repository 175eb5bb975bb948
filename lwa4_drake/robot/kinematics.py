"""The arm's chain, read once from the plant, and its kinematics at a state (eq. 4).

ChainKinematics keeps the constant data of the serial revolute chain (the
base pose, each joint's frame on its parent body, the tool point in the last
body) and evaluates the compiled forward kinematics
(robot/kinematics_kernels.chain_kinematics) at [q; q̇]: joint screws and their
rates, body twists, the tool point, its Jacobian J and J̇. No plant Context
is touched per tick; tests hold the result to Drake's own kinematics.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, RevoluteJoint

from lwa4_drake.robot.kinematics_kernels import chain_kinematics


class ArmKinematics(NamedTuple):
    """Everything kinematic at one state [q; q̇] (world frame)."""

    origins: np.ndarray  # (n, 3) o_k, origin of body k (on joint k's axis)
    screws: np.ndarray  # (n, 6) [z_k, m_k = o_k × z_k]
    screw_rates: np.ndarray  # (n, 6) [ż_k, ṁ_k]
    twists: np.ndarray  # (n, 6) [ω_k, v_k] of body k: a point x on it moves at ω_k × x + v_k
    tip: np.ndarray  # (3,) tool point
    J: np.ndarray  # (3, n) tool Jacobian
    J_dot: np.ndarray  # (3, n) its rate


class ChainKinematics:
    """The chain from the plant's base to `tool_frame`: revolute joints about their z axes,
    each body's frame the joint's child frame (checked)."""

    def __init__(self, plant: MultibodyPlant, tool_frame: Frame) -> None:
        context = plant.CreateDefaultContext()
        joints = [plant.get_joint(index) for index in plant.GetJointIndices(
            tool_frame.model_instance()) if isinstance(plant.get_joint(index), RevoluteJoint)]
        rotations, translations = [], []
        for joint in joints:
            if not np.array_equal(joint.revolute_axis(), [0.0, 0.0, 1.0]) or not np.allclose(
                    joint.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix4(), np.eye(4)):
                raise ValueError(f"{joint.name()}: expected a z-axis joint on the body frame")
            X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
            rotations.append(X_PF.rotation().matrix())
            translations.append(X_PF.translation())
        X_WB = joints[0].parent_body().body_frame().CalcPoseInWorld(context)
        last = joints[-1].child_body().body_frame()
        # owned C-ordered copies of Drake's (F-ordered, read-only) arrays: numba's dispatch
        # types those fastest
        self.base_rotation = np.array(X_WB.rotation().matrix(), order="C")
        self.base_translation = np.array(X_WB.translation())
        self.joint_rotations = np.array(rotations)
        self.joint_translations = np.array(translations)
        self.tool_point = np.array(tool_frame.CalcPose(context, last).translation())
        self.num_joints = len(joints)
        #: The joints' child bodies, base to tool.
        self.bodies = [joint.child_body() for joint in joints]

    @property
    def constants(self) -> tuple[np.ndarray, ...]:
        """The chain's constant arrays, in the order the compiled kernels take them."""
        return (self.base_rotation, self.base_translation, self.joint_rotations,
                self.joint_translations, self.tool_point)

    def __call__(self, q: np.ndarray, qdot: np.ndarray) -> ArmKinematics:
        return ArmKinematics(*chain_kinematics(q, qdot, *self.constants))
