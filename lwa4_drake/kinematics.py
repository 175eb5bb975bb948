"""Point Jacobians J and their rates J̇ from the joints' screw axes (Plücker coordinates).

Joint j of a serial revolute chain is the line through o_j along the unit axis
z_j, with moment m_j = o_j × z_j. The translational Jacobian of a world point p
on a body moved by joints 1..b is

    J[:, j] = z_j × (p − o_j) = m_j − p × z_j   for j <= b, 0 otherwise   (eq. 4)

Each axis is carried by the spatial velocity of its parent body,
(ω_j⁻, v_j⁻) = Σ_{i<j} q̇_i (z_i, m_i), so ż_j = ω_j⁻ × z_j and
ṁ_j = ω_j⁻ × m_j + v_j⁻ × z_j, and

    J̇[:, j] = ṁ_j − p × ż_j − ṗ × z_j,   ṗ = J q̇.

Drake supplies the body poses (forward kinematics) and, in the tests, the
reference Jacobian (`CalcJacobianTranslationalVelocity`) and bias acceleration
J̇q̇ (`CalcBiasTranslationalAcceleration`). Drake has no full J̇, which the
null-space term (13) needs through J̇⁺; computing J and J̇ from the same axes
keeps them consistent, batches any number of points into a few matrix
products and costs no pydrake call per point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis, broadcasting (np.cross costs ~10x more in overhead)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1)


def skew(points: np.ndarray) -> np.ndarray:
    """(k, 3, 3) matrices [p]× with [p]× v = p × v."""
    S = np.zeros((points.shape[0], 9))
    S[:, [7, 2, 3]] = points
    S[:, [5, 6, 1]] = -points
    return S.reshape(-1, 3, 3)


def moving_mask(joint_counts: np.ndarray, num_joints: int) -> np.ndarray:
    """(k, 1, n) mask: joint j moves point i iff j < joint_counts[i]."""
    return (np.arange(num_joints)[None, :] < np.asarray(joint_counts)[:, None])[:, None, :]


@dataclass(frozen=True)
class JointScrews:
    """Axes z (n,3) and moments m = o × z (n,3) of the n revolute joints, in chain order."""

    axes: np.ndarray
    moments: np.ndarray

    @classmethod
    def from_axes(cls, axes: np.ndarray, origins: np.ndarray) -> JointScrews:
        return cls(axes=axes, moments=cross(origins, axes))

    @property
    def num_joints(self) -> int:
        return self.axes.shape[0]

    def jacobians(self, points: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """(k, 3, n) translational Jacobians of k world points; `mask` from moving_mask()."""
        return (self.moments.T[None] - skew(points) @ self.axes.T) * mask

    def jacobians_and_rates(
        self, points: np.ndarray, mask: np.ndarray, qdot: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(J, J̇), each (k, 3, n), of k world points moving with the chain at q̇."""
        J = self.jacobians(points, mask)
        z_rates, m_rates = self.axes * qdot[:, None], self.moments * qdot[:, None]
        omega = np.cumsum(z_rates, axis=0) - z_rates  # ω_j⁻
        velocity = np.cumsum(m_rates, axis=0) - m_rates  # v_j⁻
        axes_dot = cross(omega, self.axes)
        moments_dot = cross(omega, self.moments) + cross(velocity, self.axes)
        point_rates = J @ qdot
        J_dot = (
            moments_dot.T[None] - skew(points) @ axes_dot.T - skew(point_rates) @ self.axes.T
        ) * mask
        return J, J_dot


class ChainKinematics:
    """Joint screws and body poses of a serial revolute chain, read off a plant Context."""

    def __init__(self, plant, joints) -> None:
        self._poses_port = plant.get_body_poses_output_port()
        self._body_indices = [int(joint.child_body().index()) for joint in joints]
        self._X_BJ = np.array(
            [joint.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix34() for joint in joints]
        )
        self._axes_J = np.array([joint.revolute_axis() for joint in joints])

    @property
    def num_joints(self) -> int:
        return len(self._body_indices)

    def body_poses(self, plant_context) -> np.ndarray:
        """(n, 3, 4) world poses [R | p] of the joints' child bodies (arm_1 .. arm_n)."""
        poses = self._poses_port.Eval(plant_context)
        return np.array([poses[i].GetAsMatrix34() for i in self._body_indices])

    def screws(self, body_poses: np.ndarray) -> JointScrews:
        R_WB, p_WB = body_poses[:, :, :3], body_poses[:, :, 3]
        R_WJ = R_WB @ self._X_BJ[:, :, :3]
        origins = p_WB + np.einsum("nij,nj->ni", R_WB, self._X_BJ[:, :, 3])
        return JointScrews.from_axes(np.einsum("nij,nj->ni", R_WJ, self._axes_J), origins)
