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

from lwa4_drake.compiled import jit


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


@jit
def chain_kinematics(q, qdot, base_rotation, base_translation, joint_rotations,
                     joint_translations, tool_point):
    """Everything kinematic at [q; q̇] for n joints.

    Returns (origins (n,3), screws (n,6) = [z, m], screw_rates (n,6) = [ż, ṁ],
    twists (n,6) = [ω_k, v_k] of body k, tip (3,), J (3,n), J̇ (3,n)); the tip is
    `tool_point` fixed in the last body.
    """
    n = q.size
    origins = np.empty((n, 3))
    screws = np.empty((n, 6))
    twists = np.empty((n, 6))
    rates = np.empty((n, 6))
    R = base_rotation.copy()
    o = base_translation.copy()
    omega = np.zeros(3)
    v = np.zeros(3)
    for k in range(n):
        o = o + R @ joint_translations[k]
        RF = R @ joint_rotations[k]
        c, s = np.cos(q[k]), np.sin(q[k])
        R = np.empty((3, 3))
        for i in range(3):
            R[i, 0] = c * RF[i, 0] + s * RF[i, 1]
            R[i, 1] = -s * RF[i, 0] + c * RF[i, 1]
            R[i, 2] = RF[i, 2]
        z = R[:, 2].copy()
        m = cross3(o, z)
        z_rate = cross3(omega, z)
        m_rate = cross3(omega, m) + cross3(v, z)
        origins[k] = o
        screws[k, :3], screws[k, 3:] = z, m
        rates[k, :3], rates[k, 3:] = z_rate, m_rate
        omega = omega + qdot[k] * z
        v = v + qdot[k] * m
        twists[k, :3], twists[k, 3:] = omega, v
    tip = o + R @ tool_point
    J = np.empty((3, n))
    for j in range(n):
        J[:, j] = screws[j, 3:] - cross3(tip, screws[j, :3])
    tip_rate = J @ qdot
    J_dot = np.empty((3, n))
    for j in range(n):
        J_dot[:, j] = (rates[j, 3:] - cross3(tip, rates[j, :3])
                       - cross3(tip_rate, screws[j, :3]))
    return origins, screws, rates, twists, tip, J, J_dot
