"""Objective vectors g for the null-space sub-task, and their rates ġ.

Every objective here has the form

    g = Σ_ij φ(d_ij) J_ciᵀ û_ij                                     (17)

with a scalar weight φ of the distance:

* exponential (the paper's new method, eq. 18): φ = v_m exp(−d/λ). For
  d <= 0 (touching or inside) φ saturates at v_m, as the paper intends.
* the earlier methods, as gradients g = k ∇f (eq. 16) with ∇d = J_cᵀ û:
  distance_sum      f = Σ d   [12], maximised:  φ = k
  distance_squared  f = Σ d²  [13], maximised:  φ = 2 k d
  reciprocal        f = Σ 1/d [14], minimised:  φ = k / d²
  with d replaced by max(d, floor) where it would make φ vanish or blow up.

û points from the obstacle to the critical point: the link is pushed away
(the paper's text says the opposite, which would pull it in; SPEC §4).

The rate follows by the product rule along q̇ (g depends on q only):

    ġ = Σ φ'(d) ḋ J_cᵀû + φ (J̇_cᵀ û + ṡ J_eᵀ û + J_cᵀ u̇),

where the critical point c = a + s e slides along the link axis at rate ṡ,
J_e = J_b − J_a is the Jacobian of the axis vector e, ḋ = û·J_c q̇ and
u̇ = (I − ûûᵀ)(J_c q̇ + ṡ e)/|c − o|. No point Jacobian is formed: each
J_cᵀ(·) is a joint-torque product of the screws (see objective_vector).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from lwa4_drake.critical_points import CriticalPoints, rowdot
from lwa4_drake.kinematics import ArmKinematics, cross


class Objective(str, Enum):
    EXPONENTIAL = "exponential"
    RECIPROCAL = "reciprocal"
    DISTANCE_SUM = "distance_sum"
    DISTANCE_SQUARED = "distance_squared"


#: Smallest centre-to-axis distance (m) used in u̇; guards a point obstacle on the axis.
RATE_DISTANCE_FLOOR_M = 1e-6


@dataclass(frozen=True)
class DistanceWeight:
    """φ(d) and dφ/dd of one objective, for a gain k.

    The gain is v_m for the exponential objective and k of (16) for the others;
    `decay_length` is λ (exponential only); `floor` (m) bounds d from below in
    the reciprocal and squared objectives.
    """

    objective: Objective
    decay_length: float = 1.0
    floor: float = 1e-3

    def __call__(self, d: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
        above = d > self.floor
        if self.objective is Objective.EXPONENTIAL:
            phi = k * np.exp(-np.maximum(d, 0.0) / self.decay_length)
            return phi, np.where(d > 0.0, -phi / self.decay_length, 0.0)
        clamped = np.maximum(d, self.floor)
        if self.objective is Objective.RECIPROCAL:
            return k / clamped**2, np.where(above, -2.0 * k / clamped**3, 0.0)
        if self.objective is Objective.DISTANCE_SQUARED:
            return 2.0 * k * clamped, np.where(above, 2.0 * k, 0.0)
        return np.full_like(d, k), np.zeros_like(d)


    def matched_gain(self, d0: float, escape_velocity: float) -> float:
        """k giving the same escape speed at distance d0 as v_m exp(−d0/λ) (fair comparison)."""
        exponential = DistanceWeight(Objective.EXPONENTIAL, self.decay_length, self.floor)
        target = exponential(np.array([d0]), escape_velocity)[0][0]
        return float(target / self(np.array([d0]), 1.0)[0][0])


def objective_vector(
    points: CriticalPoints,
    kinematics: ArmKinematics,
    weight: DistanceWeight,
    gain: float,
) -> tuple[np.ndarray, np.ndarray]:
    """g of eq. (17) and its rate ġ, both (n,), at the state of `kinematics`.

    J_cᵀû is the joint torque of a unit force û at c, S w with the wrench
    w = [c × û, û] (kinematics.JointScrews.transposed_jacobian_products), so
    ġ's three Jacobian terms are one product rule: d/dt(S w) = Ṡ w + S ẇ with
    ẇ = [ċ × û + c × u̇, u̇] and ċ = J_c q̇ + ṡ e the critical point's velocity.
    """
    screws, p = kinematics.screws, points.distance.size
    n = screws.num_joints
    if p == 0:
        return np.zeros(n), np.zeros(n)
    u, e, c, a = points.direction, points.axis_vector, points.axis_point, points.axis_start
    twist = kinematics.body_twists[points.joint_count - 1]  # (ω, v₀) of each pair's link
    omega = twist[:, :3]
    moved = cross(np.concatenate((omega, omega, omega)), np.concatenate((c, a, e)))
    c_rate = moved[:p] + twist[:, 3:]  # velocity of the material point at c
    a_rate, e_rate = moved[p:2 * p] + twist[:, 3:], moved[2 * p:]
    s_rate = np.where(
        points.sliding,
        (rowdot(points.obstacle_centre - a, e_rate) - rowdot(a_rate, e)) / rowdot(e, e),
        0.0,
    )
    w_rate = c_rate + s_rate[:, None] * e  # ċ, sliding included
    u_rate = (w_rate - u * rowdot(u, w_rate)[:, None]) / np.maximum(
        points.centre_distance, RATE_DISTANCE_FLOOR_M
    )[:, None]
    moments = cross(np.concatenate((c, w_rate, c)), np.concatenate((u, u, u_rate)))
    wrenches = np.concatenate((
        np.concatenate((moments[:p], u), axis=1),
        np.concatenate((moments[p:2 * p] + moments[2 * p:], u_rate), axis=1),
    ))
    products = screws.transposed_jacobian_products(wrenches)  # [S w, S ẇ]
    JTu = products[:, :p] * points.moved_by
    JTu_rate = (products[:, p:] + kinematics.screw_rates.transposed_jacobian_products(
        wrenches[:p])) * points.moved_by

    phi, dphi = weight(points.distance, gain)
    d_rate = rowdot(u, c_rate)
    return JTu @ phi, JTu @ (dphi * d_rate) + JTu_rate @ phi
