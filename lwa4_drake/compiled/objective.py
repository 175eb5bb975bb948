"""g = Σ φ(d) J_cᵀû (eq. 17) and its rate ġ from the per-pair terms (compiled).

The weight φ of each objective (codes of objectives.Objective, in order):

* 0 exponential (eq. 18): φ = k exp(−max(d, 0)/λ); saturates at k = v_m for d <= 0.
* 1 reciprocal, f = Σ 1/d [14], minimised:  φ = k / d²
* 2 distance_sum, f = Σ d [12], maximised:  φ = k
* 3 distance_squared, f = Σ d² [13], maximised:  φ = 2 k d
  with d replaced by max(d, floor) where it would make φ vanish or blow up.

ġ = Σ φ'(d) ḋ J_cᵀû + φ d/dt(J_cᵀû) (g depends on q only).
"""

from __future__ import annotations

import math

import numpy as np

from lwa4_drake.compiled import jit
from lwa4_drake.compiled.critical_points import critical_points
from lwa4_drake.compiled.kinematics import chain_kinematics
from lwa4_drake.compiled.linalg import dot

EXPONENTIAL, RECIPROCAL, DISTANCE_SUM, DISTANCE_SQUARED = 0, 1, 2, 3


@jit
def weight(kind: int, d: float, gain: float, decay_length: float, floor: float):
    """(φ(d), dφ/dd) of the objective `kind` for the gain k (v_m or k of (16))."""
    if kind == EXPONENTIAL:
        phi = gain * math.exp(-max(d, 0.0) / decay_length)
        return phi, (-phi / decay_length if d > 0.0 else 0.0)
    above = d > floor
    clamped = max(d, floor)
    if kind == RECIPROCAL:
        return gain / clamped**2, (-2.0 * gain / clamped**3 if above else 0.0)
    if kind == DISTANCE_SQUARED:
        return 2.0 * gain * clamped, (2.0 * gain if above else 0.0)
    return gain, 0.0


@jit
def objective_vector(kind, gain, decay_length, floor, distance, JTu, JTu_rate, d_rate):
    """(g (n,), ġ (n,)) of eq. (17) from critical_points()'s per-pair terms."""
    n = JTu.shape[1]
    g, g_dot = np.zeros(n), np.zeros(n)
    for k in range(distance.size):
        phi, dphi = weight(kind, distance[k], gain, decay_length, floor)
        g += phi * JTu[k]
        g_dot += (dphi * d_rate[k]) * JTu[k] + phi * JTu_rate[k]
    return g, g_dot


@jit
def objective_tick(q, qdot, base_rotation, base_translation, joint_rotations, joint_translations,
                   tool_point, capsule_distance, body, length, link_radius,
                   obstacle_radius, centre, line_model, kind, gain, decay_length, floor,
                   with_clearance):
    """One tick of the objective block, fused: the block's two output vectors.

    objective = [g, ġ, d, d_capsule, surface points (3p), û (3p)];
    clearance = [d_capsule, ḋ, J_cᵀn̂ (p·n), d/dt(J_cᵀn̂)·q̇] on the exact capsules
    (empty unless `with_clearance`).
    """
    origins, screws, rates, twists, _, _, _ = chain_kinematics(
        q, qdot, base_rotation, base_translation, joint_rotations, joint_translations,
        tool_point)
    distance, direction, surface, JTu, JTu_rate, d_rate = critical_points(
        capsule_distance, body, length, link_radius, obstacle_radius, centre,
        line_model, origins, screws, rates, twists)
    g, g_dot = objective_vector(kind, gain, decay_length, floor, distance, JTu, JTu_rate, d_rate)
    n, p = q.size, capsule_distance.size
    objective = np.empty(2 * n + 8 * p)
    objective[:n], objective[n:2 * n] = g, g_dot
    objective[2 * n:2 * n + p], objective[2 * n + p:2 * n + 2 * p] = distance, capsule_distance
    objective[2 * n + 2 * p:2 * n + 5 * p] = surface.ravel()
    objective[2 * n + 5 * p:] = direction.ravel()
    if not with_clearance:
        return objective, np.empty(0)
    if line_model:
        _, _, _, JTu, JTu_rate, d_rate = critical_points(
            capsule_distance, body, length, link_radius, obstacle_radius, centre,
            False, origins, screws, rates, twists)
    clearance = np.empty(p * (n + 3))
    clearance[:p], clearance[p:2 * p] = capsule_distance, d_rate
    clearance[2 * p:2 * p + p * n] = JTu.ravel()
    for k in range(p):
        clearance[2 * p + p * n + k] = dot(JTu_rate[k], qdot)
    return objective, clearance
