"""Forward kinematics of the serial revolute chain, its joint screws, J and J̇ (compiled).

Joint k turns body k about the z axis of its frame on the parent body, whose
fixed pose in that body is (R_Fk, p_Fk); body k's frame is the joint's child
frame. With R_0, o_0 the pose of the chain's base in the world:

    R_k = R_{k-1} R_Fk Rz(q_k),   o_k = o_{k-1} + R_{k-1} p_Fk,   z_k = R_k e_z

Joint k is the line through o_k along z_k, with moment m_k = o_k × z_k
(Plücker coordinates). The translational Jacobian of a world point p moved by
joints 1..b is (eq. 4)

    J[:, j] = z_j × (p − o_j) = m_j − p × z_j        for j <= b

Body k moves with the twist (ω_k, v_k) = Σ_{j<=k} q̇_j (z_j, m_j), so a world
point x fixed on it moves at ω_k × x + v_k. Each joint axis is carried by its
parent's twist: ż_j = ω_{j−1} × z_j, ṁ_j = ω_{j−1} × m_j + v_{j−1} × z_j, and

    J̇[:, j] = ṁ_j − p × ż_j − ṗ × z_j,   ṗ = J q̇.

Drake has no full J̇, which the null-space term (13) needs through J̇⁺;
computing J and J̇ from the same screws keeps them consistent. Tests hold all
of it to Drake's own kinematics and to finite differences.
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.common.jit import jit


@jit
def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of two 3-vectors."""
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@jit
def dot3(a: np.ndarray, b: np.ndarray) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


#: How many constant arrays chain_kinematics takes after q and q̇ (ChainKinematics.constants).
CHAIN_CONSTANTS = 5


@jit
def chain_kinematics(q, qdot, base_rotation, base_translation, joint_rotations,
                     joint_translations, tool_point):
    """Everything kinematic at [q; q̇] for n joints.

    Returns (origins (n,3), screws (n,6) = [z, m], screw_rates (n,6) = [ż, ṁ],
    twists (n,6) = [ω_k, v_k] of body k, tip (3,), J (3,n), J̇ (3,n)); the tip is
    `tool_point` fixed in the last body. Written in scalars: no temporaries.
    """
    n = q.size
    origins = np.empty((n, 3))
    screws = np.empty((n, 6))
    twists = np.empty((n, 6))
    rates = np.empty((n, 6))
    R = base_rotation.copy()
    RF = np.empty((3, 3))
    o = base_translation.copy()
    w = np.zeros(6)  # the parent body's twist (ω, v)
    for k in range(n):
        for i in range(3):
            o[i] += (R[i, 0] * joint_translations[k, 0] + R[i, 1] * joint_translations[k, 1]
                     + R[i, 2] * joint_translations[k, 2])
            for j in range(3):
                RF[i, j] = (R[i, 0] * joint_rotations[k, 0, j] + R[i, 1] * joint_rotations[k, 1, j]
                            + R[i, 2] * joint_rotations[k, 2, j])
        c, s = np.cos(q[k]), np.sin(q[k])
        for i in range(3):
            R[i, 0] = c * RF[i, 0] + s * RF[i, 1]
            R[i, 1] = -s * RF[i, 0] + c * RF[i, 1]
            R[i, 2] = RF[i, 2]
        z0, z1, z2 = R[0, 2], R[1, 2], R[2, 2]
        m0, m1, m2 = o[1] * z2 - o[2] * z1, o[2] * z0 - o[0] * z2, o[0] * z1 - o[1] * z0
        origins[k, 0], origins[k, 1], origins[k, 2] = o[0], o[1], o[2]
        screws[k, 0], screws[k, 1], screws[k, 2] = z0, z1, z2
        screws[k, 3], screws[k, 4], screws[k, 5] = m0, m1, m2
        # ż = ω⁻ × z, ṁ = ω⁻ × m + v⁻ × z
        rates[k, 0] = w[1] * z2 - w[2] * z1
        rates[k, 1] = w[2] * z0 - w[0] * z2
        rates[k, 2] = w[0] * z1 - w[1] * z0
        rates[k, 3] = w[1] * m2 - w[2] * m1 + w[4] * z2 - w[5] * z1
        rates[k, 4] = w[2] * m0 - w[0] * m2 + w[5] * z0 - w[3] * z2
        rates[k, 5] = w[0] * m1 - w[1] * m0 + w[3] * z1 - w[4] * z0
        for i in range(6):
            w[i] += qdot[k] * screws[k, i]
            twists[k, i] = w[i]
    tip = np.empty(3)
    for i in range(3):
        tip[i] = o[i] + R[i, 0] * tool_point[0] + R[i, 1] * tool_point[1] + R[i, 2] * tool_point[2]
    J = np.empty((3, n))
    for j in range(n):  # m_j − p × z_j
        J[0, j] = screws[j, 3] - (tip[1] * screws[j, 2] - tip[2] * screws[j, 1])
        J[1, j] = screws[j, 4] - (tip[2] * screws[j, 0] - tip[0] * screws[j, 2])
        J[2, j] = screws[j, 5] - (tip[0] * screws[j, 1] - tip[1] * screws[j, 0])
    pd = np.zeros(3)  # ṗ = J q̇
    for j in range(n):
        for i in range(3):
            pd[i] += J[i, j] * qdot[j]
    J_dot = np.empty((3, n))
    for j in range(n):  # ṁ_j − p × ż_j − ṗ × z_j
        J_dot[0, j] = (rates[j, 3] - (tip[1] * rates[j, 2] - tip[2] * rates[j, 1])
                       - (pd[1] * screws[j, 2] - pd[2] * screws[j, 1]))
        J_dot[1, j] = (rates[j, 4] - (tip[2] * rates[j, 0] - tip[0] * rates[j, 2])
                       - (pd[2] * screws[j, 0] - pd[0] * screws[j, 2]))
        J_dot[2, j] = (rates[j, 5] - (tip[0] * rates[j, 1] - tip[1] * rates[j, 0])
                       - (pd[0] * screws[j, 1] - pd[1] * screws[j, 0]))
    return origins, screws, rates, twists, tip, J, J_dot
