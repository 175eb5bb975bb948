"""Point Jacobians J and their time derivatives J̇ from the joints' screw axes.

For a serial chain of revolute joints with world axes z_j through world points
o_j, the translational Jacobian of a point p on a body moved by joints 1..b is

    J[:, j] = z_j × (p − o_j)   for j <= b,   0 otherwise          (eq. 4)

and, differentiating (z_j and o_j are fixed in the parent of joint j, which
turns with ω_j⁻ = Σ_{i<j} z_i q̇_i),

    J̇[:, j] = (ω_j⁻ × z_j) × (p − o_j) + z_j × (ṗ − ȯ_j),  ṗ = J q̇.

Drake supplies the body poses (forward kinematics) and, in the tests, the
reference Jacobian (`CalcJacobianTranslationalVelocity`) and bias acceleration
J̇q̇ (`CalcBiasTranslationalAcceleration`). Drake has no full J̇, which the
null-space term (13) needs through J̇⁺; computing J and J̇ from the same axes
keeps them consistent and costs no pydrake call per point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis, broadcasting (np.cross costs ~10x more in overhead)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1)


@dataclass(frozen=True)
class JointScrews:
    """World axes (n,3) and axis points (n,3) of the n revolute joints, in chain order."""

    axes: np.ndarray
    origins: np.ndarray

    @classmethod
    def from_joint_frames(cls, X_WJ: list[RigidTransform], axes_J: np.ndarray) -> JointScrews:
        """From each joint's child-side frame pose and its axis in that frame."""
        axes = np.array([X.rotation().matrix() @ a for X, a in zip(X_WJ, axes_J, strict=True)])
        origins = np.array([X.translation() for X in X_WJ])
        return cls(axes=axes, origins=origins)

    @property
    def num_joints(self) -> int:
        return self.axes.shape[0]

    def _moving_mask(self, joint_counts: np.ndarray) -> np.ndarray:
        """(k, n) mask: joint j moves point i iff j < joint_counts[i]."""
        return np.arange(self.num_joints)[None, :] < np.asarray(joint_counts)[:, None]

    def jacobians(self, points: np.ndarray, joint_counts: np.ndarray) -> np.ndarray:
        """(k, 3, n) translational Jacobians of k world points; point i moves with
        joints 1..joint_counts[i]."""
        lever = points[:, None, :] - self.origins[None, :, :]  # (k, n, 3)
        columns = cross(self.axes[None, :, :], lever)  # (k, n, 3)
        columns *= self._moving_mask(joint_counts)[:, :, None]
        return columns.transpose(0, 2, 1)

    def jacobian_derivatives(
        self, points: np.ndarray, joint_counts: np.ndarray, qdot: np.ndarray
    ) -> np.ndarray:
        """(k, 3, n) time derivatives J̇ of the same Jacobians along q̇."""
        rates = self.axes * qdot[:, None]  # z_i q̇_i, (n, 3)
        omega_before = np.cumsum(rates, axis=0) - rates  # ω_j⁻
        axis_rates = cross(omega_before, self.axes)  # ż_j
        moments = cross(rates, self.origins)  # q̇_i z_i × o_i
        origin_rates = cross(omega_before, self.origins) - (
            np.cumsum(moments, axis=0) - moments
        )  # ȯ_j
        J = self.jacobians(points, joint_counts)
        point_rates = J @ qdot  # ṗ, (k, 3)
        lever = points[:, None, :] - self.origins[None, :, :]
        columns = cross(axis_rates[None], lever) + cross(
            self.axes[None], point_rates[:, None, :] - origin_rates[None]
        )
        columns *= self._moving_mask(joint_counts)[:, :, None]
        return columns.transpose(0, 2, 1)


class ChainKinematics:
    """Joint screws and body poses of a serial revolute chain, read off a plant Context."""

    def __init__(self, plant, joints) -> None:
        self._poses_port = plant.get_body_poses_output_port()
        self._body_indices = [int(joint.child_body().index()) for joint in joints]
        self._X_BJ = [joint.frame_on_child().GetFixedPoseInBodyFrame() for joint in joints]
        self._axes_J = np.array([joint.revolute_axis() for joint in joints])

    def body_poses(self, plant_context) -> list[RigidTransform]:
        """World poses of the joints' child bodies (arm_1_link .. arm_n_link)."""
        poses = self._poses_port.Eval(plant_context)
        return [poses[i] for i in self._body_indices]

    def screws(self, body_poses: list[RigidTransform]) -> JointScrews:
        X_WJ = [X_WB @ X_BJ for X_WB, X_BJ in zip(body_poses, self._X_BJ, strict=True)]
        return JointScrews.from_joint_frames(X_WJ, self._axes_J)
