"""The control law of eqs. (8), (11)-(13) on plain arrays (compiled).

    τ = M (J⁺ (ẍ_d + K_v ė + K_p e − J̇q̇) + θ̈_N) + N                      (11)
    J⁺ = Jᵀ(JJᵀ + μ²I)⁻¹                                                  (8)
    ė_N = P (g − q̇),  P = I − J⁺J                                        (12), (35)
    θ̈_N = P ġ + Ṗ g + K_N ė_N,  Ṗ = −(J̇⁺J + J⁺J̇)                        (13), corrected
    J̇⁺ = J̇ᵀA⁻¹ − J⁺(J̇Jᵀ + JJ̇ᵀ)A⁻¹,  A = JJᵀ + μ²I

"strict" adds J⁺J̇Pg, which makes J θ̈_N = 0 (SPEC §3). μ² = μ_max²(1 −
(σ_min/σ_0)²) below the threshold σ_0 (damped least squares; the rate treats
μ as constant), 0 above it. Only the `active` joints and the task `rows` take
part; held joints follow q̈ = K_p (q_hold − q) − K_v q̇ and their motion is
taken out of the task acceleration.
"""

from __future__ import annotations

import math

import numpy as np

from lwa4_drake.common.jit import jit
from lwa4_drake.common.linalg import inverse, mm, mv, symmetric_min_eigenvalue
from lwa4_drake.robot.kinematics_kernels import chain_kinematics

#: controller_tick's status codes.
OK, NOT_FINITE, TOO_FAST = 0, 1, 2


@jit
def model_vector(M, bias, J):
    """The "model" port's layout: [M (n²), C(q, q̇)q̇ (n), J (3n)]."""
    return np.concatenate((M.ravel(), bias, J.ravel()))


@jit
def saturated_objective(objective: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """The objective vector with g clipped to ±limits and ġ zero where g is clipped (or not
    finite); a NaN g stays NaN. Compiled: it runs every tick of the limits presets."""
    n = limits.size
    out = objective.copy()
    for i in range(n):
        g = objective[i]
        if not abs(g) < limits[i]:
            out[n + i] = 0.0
        if g > limits[i]:
            out[i] = limits[i]
        elif g < -limits[i]:
            out[i] = -limits[i]
    return out


@jit
def pseudo_inverse(J: np.ndarray, threshold: float, max_damping: float):
    """(J⁺, A⁻¹, σ_min, μ²) of eq. (8) with damped least squares below σ_min = threshold."""
    A = mm(J, J.T)
    sigma_min = math.sqrt(max(symmetric_min_eigenvalue(A), 0.0))
    mu_sq = 0.0
    if sigma_min < threshold:
        mu_sq = max_damping**2 * (1.0 - (sigma_min / threshold) ** 2)
        A = A + mu_sq * np.eye(A.shape[0])
    A_inv = inverse(A)
    return mm(J.T, A_inv), A_inv, sigma_min, mu_sq


@jit
def pseudo_inverse_rate(J, J_dot, J_pinv, A_inv):
    """J̇⁺ = J̇ᵀA⁻¹ − J⁺(J̇Jᵀ + JJ̇ᵀ)A⁻¹ (μ held constant)."""
    return mm(J_dot.T, A_inv) - mm(mm(J_pinv, mm(J_dot, J.T) + mm(J, J_dot.T)), A_inv)


@jit
def task_space_law(q, qdot, M, N, tip, J_full, J_dot_full, x_d, xdot_d, xddot_d, g, g_dot,
                   q_hold, kp, kv, kn, strict, threshold, max_damping, active, held, rows):
    """(τ, q̈, e, ė_N (zero at held joints), μ², J⁺ (na×m), P (na×na)) of eqs. (11)-(13)."""
    n = q.size
    e = x_d - tip
    task_acc_full = xddot_d + kv * (xdot_d - mv(J_full, qdot)) + kp * e - mv(J_dot_full, qdot)
    qddot = np.zeros(n)
    for i in held:
        qddot[i] = kp * (q_hold[i] - q[i]) - kv * qdot[i]
    m, na = rows.size, active.size
    J, J_dot = np.empty((m, na)), np.empty((m, na))
    task_acc = np.empty(m)
    for r in range(m):
        task_acc[r] = task_acc_full[rows[r]]
        for i in held:
            task_acc[r] -= J_full[rows[r], i] * qddot[i]
        for c in range(na):
            J[r, c] = J_full[rows[r], active[c]]
            J_dot[r, c] = J_dot_full[rows[r], active[c]]
    g_a, g_dot_a, qdot_a = g[active], g_dot[active], qdot[active]
    J_pinv, A_inv, _, mu_sq = pseudo_inverse(J, threshold, max_damping)
    J_pinv_dot = pseudo_inverse_rate(J, J_dot, J_pinv, A_inv)
    P = np.eye(na) - mm(J_pinv, J)
    P_dot = -(mm(J_pinv_dot, J) + mm(J_pinv, J_dot))
    e_null = mv(P, g_a - qdot_a)
    theta_ddot = mv(P, g_dot_a) + mv(P_dot, g_a) + kn * e_null
    if strict:
        theta_ddot = theta_ddot + mv(J_pinv, mv(J_dot, mv(P, g_a)))
    qddot_a = mv(J_pinv, task_acc) + theta_ddot
    null_space_error = np.zeros(n)
    for c in range(na):
        qddot[active[c]] = qddot_a[c]
        null_space_error[active[c]] = e_null[c]
    return mv(M, qddot) + N, qddot, e, null_space_error, mu_sq, J_pinv, P


@jit
def controller_tick(q, qdot, M, N, motion, objective, q_hold, base_rotation, base_translation,
                    joint_rotations, joint_translations, tool_point, gains, strict, damping,
                    active, held, rows, divergence_speed):
    """One tick of the controller block, fused: (τ, q̈, log, J, status).

    gains = [K_p, K_v, K_N], damping = [σ_0, μ_max]; g and ġ are the first 2n entries of
    `objective`; log = [tip (3), e (3), ė_N (n), μ² (1), x_d (3), objective]; status is
    OK, NOT_FINITE (state or torque) or TOO_FAST (a joint above divergence_speed).
    """
    _, _, _, _, tip, J, J_dot = chain_kinematics(
        q, qdot, base_rotation, base_translation, joint_rotations, joint_translations,
        tool_point)
    return law_tick(q, qdot, M, N, motion, objective, tip, J, J_dot, q_hold, gains, strict,
                    damping, active, held, rows, divergence_speed)


@jit
def law_tick(q, qdot, M, N, motion, objective, tip, J, J_dot, q_hold, gains, strict, damping,
             active, held, rows, divergence_speed):
    """controller_tick at the tip, J and J̇ of chain_kinematics."""
    n = q.size
    torque, qddot, e, e_null, mu_sq, _, _ = task_space_law(
        q, qdot, M, N, tip, J, J_dot, motion[:3], motion[3:6], motion[6:], objective[:n],
        objective[n:2 * n], q_hold, gains[0], gains[1], gains[2], strict, damping[0],
        damping[1], active, held, rows)
    log = np.empty(n + 10 + objective.size)
    log[:3], log[3:6], log[6:6 + n] = tip, e, e_null
    log[6 + n] = mu_sq
    log[7 + n:10 + n] = motion[:3]
    log[10 + n:] = objective
    status = OK
    for i in range(n):
        if not (np.isfinite(q[i]) and np.isfinite(qdot[i]) and np.isfinite(torque[i])):
            return torque, qddot, log, J, NOT_FINITE
        if abs(qdot[i]) > divergence_speed:
            status = TOO_FAST
    return torque, qddot, log, J, status
