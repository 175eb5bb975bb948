"""g = Σ φ(d) J_cᵀû (eq. 17) and its rate ġ from the per-pair terms (compiled).

The weight φ of each objective (codes of objectives.Objective, in order):

* 0 exponential (eq. 18): φ = k exp(−max(d, 0)/λ); saturates at k = v_m for d <= 0.
* 1 reciprocal, f = Σ 1/d [14], minimised:  φ = k / d²
* 2 distance_sum, f = Σ d [12], maximised:  φ = k
* 3 distance_squared, f = Σ d² [13], maximised:  φ = 2 k d
  with d replaced by max(d, floor) where it would make φ vanish or blow up.

ġ = Σ φ'(d) ḋ J_cᵀû + φ d/dt(J_cᵀû), ḋ and d/dt(J_cᵀû) including a moving
obstacle's motion (geometry/critical_points_kernels.py).

A moving obstacle raises the response before it arrives (the look-ahead τ):
φ is evaluated at the distance it would have after τ seconds of its own
approach, d_τ = d − τ max(0, û·v_o), û·v_o the speed of the obstacle's
critical point towards the link; ḋ_τ = ḋ − τ d/dt(û·v_o) while it approaches.
τ = 0, or a static obstacle, is the paper's law (17)-(18). Only the obstacle's
own motion counts: the arm's is what g commands.
"""

from __future__ import annotations

import math

import numpy as np

from lwa4_drake.common.jit import jit
from lwa4_drake.common.linalg import dot
from lwa4_drake.geometry.critical_points_kernels import critical_points
from lwa4_drake.robot.kinematics_kernels import chain_kinematics

#: The clearance vector holds CLEARANCE_FIELDS + n numbers per pair: d, ḋ, J_cᵀn̂ (n), ḧ's
#: drift, the robot's own part of it, and the three speeds an error in the critical point
#: can expose (geometry/critical_points_kernels.py).
CLEARANCE_FIELDS = 7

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
def objective_vector(kind, gain, decay_length, floor, look_ahead, distance, JTu, JTu_rate,
                     d_rate, obstacle_rate, obstacle_drift):
    """(g (n,), ġ (n,)) of eq. (17) from critical_points()'s per-pair terms, φ at the
    look-ahead distance d_τ (module docstring); d/dt(û·v_o) = −drift."""
    n = JTu.shape[1]
    g, g_dot = np.zeros(n), np.zeros(n)
    for k in range(distance.size):
        d, rate = distance[k], d_rate[k]
        if look_ahead > 0.0 and obstacle_rate[k] > 0.0:
            d -= look_ahead * obstacle_rate[k]
            rate += look_ahead * obstacle_drift[k]
        phi, dphi = weight(kind, d, gain, decay_length, floor)
        for i in range(n):  # (in scalars: array expressions would allocate a pair)
            g[i] += phi * JTu[k, i]
            g_dot[i] += (dphi * rate) * JTu[k, i] + phi * JTu_rate[k, i]
    return g, g_dot


@jit
def objective_tick(q, qdot, capsule_distance, motion, gain, base_rotation, base_translation,
                   joint_rotations, joint_translations, tool_point, body, start, extent,
                   link_radius, obstacle_of_pair, obstacle_radius, from_drake, line_model, kind,
                   decay_length, floor, look_ahead, with_clearance):
    """One tick of the objective block, fused: the block's two output vectors.

    objective = [g, ġ, d, d_capsule, surface points (3p), û (3p), ḋ (p), û·v_o (p)];
    clearance = [d_capsule, ḋ, J_cᵀn̂ (p·n), d/dt(J_cᵀn̂)·q̇ + the obstacle's drift (p),
    d/dt(J_cᵀn̂)·q̇ alone (p), the speeds an error in the critical point can expose (p × 3,
    critical_points)] on the exact capsules (empty unless `with_clearance`).
    """
    origins, screws, rates, twists, _, _, _ = chain_kinematics(
        q, qdot, base_rotation, base_translation, joint_rotations, joint_translations,
        tool_point)
    return objective_from(qdot, origins, screws, rates, twists, capsule_distance, motion, gain,
                          body, start, extent, link_radius, obstacle_of_pair, obstacle_radius,
                          from_drake, line_model, kind, decay_length, floor, look_ahead,
                          with_clearance)


@jit
def objective_from(qdot, origins, screws, rates, twists, capsule_distance, motion, gain, body,
                   start, extent, link_radius, obstacle_of_pair, obstacle_radius, from_drake,
                   line_model, kind, decay_length, floor, look_ahead, with_clearance):
    """objective_tick at the origins, screws, their rates and the twists of chain_kinematics."""
    pairs = (capsule_distance, body, start, extent, link_radius, obstacle_of_pair,
             obstacle_radius, motion, from_drake)
    distance, direction, surface, JTu, JTu_rate, d_rate, obstacle_rate, obstacle_drift, \
        across = critical_points(*pairs, line_model, origins, screws, rates, twists)
    g, g_dot = objective_vector(kind, gain, decay_length, floor, look_ahead, distance, JTu,
                                JTu_rate, d_rate, obstacle_rate, obstacle_drift)
    n, p = qdot.size, capsule_distance.size
    # the exact capsules' terms: this model's, or for the line model the capsule model's (a
    # static sphere's distance Drake's, the others' the closed form)
    exact, JTu_x, JTu_rate_x, d_rate_x, drift_x, across_x = (
        distance, JTu, JTu_rate, d_rate, obstacle_drift, across)
    if line_model:
        exact, _, _, JTu_x, JTu_rate_x, d_rate_x, _, drift_x, across_x = critical_points(
            *pairs, False, origins, screws, rates, twists)
    objective = np.empty(2 * n + 10 * p)
    objective[:n], objective[n:2 * n] = g, g_dot
    objective[2 * n:2 * n + p] = distance
    objective[2 * n + p:2 * n + 2 * p] = exact
    objective[2 * n + 2 * p:2 * n + 5 * p] = surface.ravel()
    objective[2 * n + 5 * p:2 * n + 8 * p] = direction.ravel()
    objective[2 * n + 8 * p:2 * n + 9 * p] = d_rate
    objective[2 * n + 9 * p:] = obstacle_rate
    if not with_clearance:
        return objective, np.empty(0)
    clearance = np.empty(p * (n + CLEARANCE_FIELDS))
    clearance[:p], clearance[p:2 * p] = exact, d_rate_x
    clearance[2 * p:2 * p + p * n] = JTu_x.ravel()
    for k in range(p):
        robot_drift = dot(JTu_rate_x[k], qdot)  # d/dt(J_cᵀn̂)·q̇: the robot's own part of ḧ
        clearance[2 * p + p * n + k] = robot_drift + drift_x[k]
        clearance[3 * p + p * n + k] = robot_drift
    clearance[4 * p + p * n:] = across_x.ravel()
    return objective, clearance
