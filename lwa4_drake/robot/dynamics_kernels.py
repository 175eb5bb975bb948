"""The chain's rigid-body dynamics, compiled: M (CRBA), the bias C(q, q̇)q̇ and the gravity
forces τ_g (RNEA), in the world frame with spatial vectors at the world's origin.

The terms are Drake's: M v̇ + C(q, v)v = τ_g(q) + τ (MultibodyPlant's CalcMassMatrix,
CalcBiasTerm and CalcGravityGeneralizedForces), and tests hold them to Drake's to 1e-12.

Motion vectors are [ω; v_O], v_O the speed of the body's point at the world's origin, so a
joint's screw is S_k = [z_k; m_k = o_k × z_k] (robot/kinematics_kernels.py) and body k's
twist V_k = Σ_{j<=k} S_j q̇_j. Force vectors are [n_O; f], the moment about the origin.
Body k's spatial inertia about the origin, with its mass m, centre of mass c and rotational
inertia I_c about it (all in the world),

    I_k = [[I_c + m(|c|² 1 − c cᵀ),  m[c]×],
           [−m[c]×,                  m 1  ]].

CRBA (R. Featherstone, "Rigid Body Dynamics Algorithms", Springer 2008, §6.2): with the
composite inertias I^C_k = Σ_{l>=k} I_l of the serial chain, M_ij = S_iᵀ I^C_max(i,j) S_j.

RNEA (ibid. §5.3): A_k = A_{k−1} + S_k q̈_k + V_k ×ₘ S_k q̇_k, F_k = I_k A_k + V_k ×* I_k V_k,
τ_k = S_kᵀ Σ_{l>=k} F_l, where [ω; v] ×ₘ [ω'; v'] = [ω × ω'; ω × v' + v × ω'] and
[ω; v] ×* [n; f] = [ω × n + v × f; ω × f]. With A_0 = 0 and q̈ = 0 it gives C(q, q̇)q̇; with
q̇ = 0, q̈ = 0 and A_0 = [0; −g] it gives −τ_g.
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.common.jit import jit
from lwa4_drake.robot.kinematics_kernels import cross3


@jit
def body_frames(q, base_rotation, base_translation, joint_rotations, joint_translations):
    """(R_k (n, 3, 3), o_k (n, 3)): R_k = R_{k−1} R_Fk Rz(q_k), o_k = o_{k−1} + R_{k−1} p_Fk."""
    n = q.size
    rotations = np.empty((n, 3, 3))
    origins = np.empty((n, 3))
    parent_rotation = base_rotation.copy()
    parent_origin = base_translation.copy()
    turn = np.zeros((3, 3))
    turn[2, 2] = 1.0
    for k in range(n):
        c, s = np.cos(q[k]), np.sin(q[k])
        turn[0, 0], turn[0, 1], turn[1, 0], turn[1, 1] = c, -s, s, c
        origins[k] = parent_origin + parent_rotation @ joint_translations[k]
        rotations[k] = parent_rotation @ joint_rotations[k] @ turn
        parent_rotation = rotations[k]
        parent_origin = origins[k]
    return rotations, origins


@jit
def spatial_inertias(rotations, origins, masses, coms, inertias):
    """(n, 6, 6): each body's spatial inertia about the world's origin, in the world, from its
    mass, centre of mass (its frame) and rotational inertia about the centre (its frame)."""
    n = masses.size
    out = np.zeros((n, 6, 6))
    for k in range(n):
        R, m = rotations[k], masses[k]
        c = origins[k] + R @ coms[k]
        outer = np.outer(c, c)
        angular = R @ inertias[k] @ R.T + m * (np.dot(c, c) * np.eye(3) - outer)
        skew = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
        out[k, :3, :3] = angular
        out[k, :3, 3:] = m * skew
        out[k, 3:, :3] = -m * skew
        out[k, 3:, 3:] = m * np.eye(3)
    return out


@jit
def joint_screws(rotations, origins):
    """(n, 6): S_k = [z_k; o_k × z_k]."""
    n = origins.shape[0]
    screws = np.empty((n, 6))
    for k in range(n):
        z = rotations[k][:, 2].copy()
        screws[k, :3] = z
        screws[k, 3:] = cross3(origins[k], z)
    return screws


@jit
def mass_matrix_from(screws, body_inertias):
    """M (n × n) by CRBA over the serial chain."""
    n = screws.shape[0]
    M = np.empty((n, n))
    composite = np.zeros((6, 6))
    for k in range(n - 1, -1, -1):
        composite += body_inertias[k]
        column = composite @ screws[k]
        for i in range(k + 1):
            M[i, k] = np.dot(screws[i], column)
            M[k, i] = M[i, k]
    return M


@jit
def _motion_cross(a, b):
    out = np.empty(6)
    out[:3] = cross3(a[:3], b[:3])
    out[3:] = cross3(a[:3], b[3:]) + cross3(a[3:], b[:3])
    return out


@jit
def _force_cross(a, f):
    out = np.empty(6)
    out[:3] = cross3(a[:3], f[:3]) + cross3(a[3:], f[3:])
    out[3:] = cross3(a[:3], f[3:])
    return out


@jit
def inverse_dynamics_from(screws, body_inertias, qdot, qddot, base_acceleration):
    """τ = Σ S_kᵀ F (RNEA, module docstring) for the chain's screws and inertias."""
    n = screws.shape[0]
    forces = np.empty((n, 6))
    twist = np.zeros(6)
    acceleration = base_acceleration.copy()
    for k in range(n):
        joint_motion = screws[k] * qdot[k]
        twist = twist + joint_motion
        acceleration = acceleration + screws[k] * qddot[k] + _motion_cross(twist, joint_motion)
        forces[k] = body_inertias[k] @ acceleration + _force_cross(twist,
                                                                    body_inertias[k] @ twist)
    tau = np.empty(n)
    total = np.zeros(6)
    for k in range(n - 1, -1, -1):
        total += forces[k]
        tau[k] = np.dot(screws[k], total)
    return tau


@jit
def chain_dynamics(q, qdot, base_rotation, base_translation, joint_rotations,
                   joint_translations, masses, coms, inertias, gravity):
    """(M, C(q, q̇)q̇, τ_g) of the chain at [q; q̇]."""
    rotations, origins = body_frames(q, base_rotation, base_translation, joint_rotations,
                                     joint_translations)
    screws = joint_screws(rotations, origins)
    body_inertias = spatial_inertias(rotations, origins, masses, coms, inertias)
    zero = np.zeros(q.size)
    bias = inverse_dynamics_from(screws, body_inertias, qdot, zero, np.zeros(6))
    fall = np.zeros(6)
    fall[3:] = -gravity
    tau_g = -inverse_dynamics_from(screws, body_inertias, zero, zero, fall)
    return mass_matrix_from(screws, body_inertias), bias, tau_g
