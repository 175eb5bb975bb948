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
from pydrake.multibody.tree import JacobianWrtVariable


_NEXT, _PREVIOUS = np.array([1, 2, 0]), np.array([2, 0, 1])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis, broadcasting (np.cross costs twice as much in overhead)."""
    return a[..., _NEXT] * b[..., _PREVIOUS] - a[..., _PREVIOUS] * b[..., _NEXT]


_SKEW_PLUS, _SKEW_MINUS = np.array([7, 2, 3]), np.array([5, 6, 1])


def skew(points: np.ndarray) -> np.ndarray:
    """(k, 3, 3) matrices [p]× with [p]× v = p × v."""
    S = np.zeros((points.shape[0], 9))
    S[:, _SKEW_PLUS] = points
    S[:, _SKEW_MINUS] = -points
    return S.reshape(-1, 3, 3)


def moving_mask(joint_counts: np.ndarray, num_joints: int) -> np.ndarray:
    """(k, 1, n) mask: joint j moves point i iff j < joint_counts[i]."""
    return (np.arange(num_joints)[None, :] < np.asarray(joint_counts)[:, None])[:, None, :]


@dataclass(frozen=True)
class JointScrews:
    """Plücker coordinates [z_j, m_j = o_j × z_j] of the n revolute joints: rows of (n, 6)."""

    plucker: np.ndarray

    @property
    def axes(self) -> np.ndarray:
        return self.plucker[:, :3]

    @property
    def moments(self) -> np.ndarray:
        return self.plucker[:, 3:]

    @property
    def num_joints(self) -> int:
        return self.plucker.shape[0]

    def jacobians(self, points: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """(k, 3, n) translational Jacobians of k world points; `mask` from moving_mask()."""
        return (self.moments.T[None] - skew(points) @ self.axes.T) * mask

    def body_twists(self, qdot: np.ndarray) -> np.ndarray:
        """(n, 6): row k−1 is the twist (ω, v₀) = Σ_{j<=k} q̇_j (z_j, m_j) of a body moved by
        joints 1..k; a world point x fixed on that body moves at ω × x + v₀."""
        return (self.plucker * qdot[:, None]).cumsum(axis=0)

    def transposed_jacobian_products(self, wrenches: np.ndarray) -> np.ndarray:
        """(n, k) columns J(x_i)ᵀ f_i for wrenches rows w_i = [x_i × f_i, f_i] (k, 6).

        Screw–wrench duality: (z_j × (x − o_j))·f = z_j·(x × f) + m_j·f, so the
        transposed Jacobian of a point needs no Jacobian; joints that do not
        move x_i are masked by the caller.
        """
        return self.plucker @ wrenches.T

    def rates(self, body_twists: np.ndarray) -> JointScrews:
        """(ż, ṁ) as a JointScrews, given body_twists = self.body_twists(q̇): each axis is
        carried by its parent's twist, the body twist of the joint before it."""
        n = self.num_joints
        parent = np.concatenate((np.zeros((1, 6)), body_twists[:-1]))  # (ω_j⁻, v_j⁻)
        omega, axes = parent[:, :3], self.axes
        # ż = ω⁻ × z and ṁ = ω⁻ × m + v⁻ × z, in one cross product of stacked rows.
        products = cross(np.concatenate((omega, omega, parent[:, 3:])),
                         np.concatenate((axes, self.moments, axes)))
        return JointScrews(np.concatenate(
            (products[:n], products[n:2 * n] + products[2 * n:]), axis=1))

    def jacobian_rates(
        self, points: np.ndarray, J: np.ndarray, mask: np.ndarray, qdot: np.ndarray,
        rates: JointScrews,
    ) -> np.ndarray:
        """(k, 3, n) J̇ of k world points with Jacobians J, given the screw rates at q̇."""
        return (rates.moments.T[None] - skew(points) @ rates.axes.T
                - skew(J @ qdot) @ self.axes.T) * mask

    def jacobians_and_rates(
        self, points: np.ndarray, mask: np.ndarray, qdot: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(J, J̇), each (k, 3, n), of k world points moving with the chain at q̇."""
        J = self.jacobians(points, mask)
        return J, self.jacobian_rates(points, J, mask, qdot,
                                      self.rates(self.body_twists(qdot)))


@dataclass(frozen=True)
class ArmKinematics:
    """Everything kinematic at one state [q; q̇]."""

    q: np.ndarray
    qdot: np.ndarray
    screws: JointScrews  # [z_j, m_j] of the joints
    screw_rates: JointScrews  # [ż_j, ṁ_j]
    body_twists: np.ndarray  # (n, 6) JointScrews.body_twists(q̇)
    tip: np.ndarray  # (3,) tool point
    J: np.ndarray  # (3, n) tool Jacobian
    J_dot: np.ndarray  # (3, n) its rate


class ChainKinematics:
    """Joint screws of a serial revolute chain and its tool point, from one plant Context.

    One Drake call gives the tool's spatial Jacobian [ω; v] (6×n): since every
    joint moves the tool, its angular rows are the world axes z_j, and its
    translational rows z_j × (p − o_j) = m_j − p × z_j give the moments m_j.
    """

    def __init__(self, plant, tool_frame) -> None:
        self._plant = plant
        self._tool = tool_frame
        self._world = plant.world_frame()
        self._origin = np.zeros(3)
        n = plant.num_velocities()
        self._tool_mask = moving_mask(np.array([n]), n)

    def tool_kinematics(self, plant_context) -> tuple[JointScrews, np.ndarray, np.ndarray]:
        """(screws, tool position p (3,), tool Jacobian J = ∂p/∂q (3×n))."""
        J6 = self._plant.CalcJacobianSpatialVelocity(
            plant_context, JacobianWrtVariable.kV, self._tool, self._origin, self._world,
            self._world)
        tip = self._plant.CalcPointsPositions(
            plant_context, self._tool, self._origin, self._world)[:, 0]
        axes, J = J6[:3].T, J6[3:]
        return JointScrews(np.concatenate((axes, J.T + cross(tip, axes)), axis=1)), tip, J

    def arm_kinematics(self, plant_context, q: np.ndarray, qdot: np.ndarray) -> ArmKinematics:
        """The screws, their rates, the body twists, the tool point, J and J̇ at [q; q̇]
        (`plant_context` set to that state)."""
        screws, tip, J = self.tool_kinematics(plant_context)
        twists = screws.body_twists(qdot)
        rates = screws.rates(twists)
        J_dot = screws.jacobian_rates(tip[None], J[None], self._tool_mask, qdot, rates)[0]
        return ArmKinematics(q, qdot, screws, rates, twists, tip, J, J_dot)
