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
           [−m[c]×,                  m 1  ]],

is kept as (m, h = m c, Ī = I_c + m(|c|² 1 − c cᵀ)): I [ω; v] = [Ī ω + h × v; m v − h × ω].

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


@jit
def _matmul3(A, B, out):
    """out = A B (3 × 3), no allocation."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@jit
def body_frames(q, base_rotation, base_translation, joint_rotations, joint_translations):
    """(R_k (n, 3, 3), o_k (n, 3)): R_k = R_{k−1} R_Fk Rz(q_k), o_k = o_{k−1} + R_{k−1} p_Fk."""
    n = q.size
    rotations = np.empty((n, 3, 3))
    origins = np.empty((n, 3))
    parent = base_rotation.copy()
    origin = base_translation.copy()
    fixed = np.empty((3, 3))
    for k in range(n):
        p = joint_translations[k]
        for i in range(3):
            origin[i] += parent[i, 0] * p[0] + parent[i, 1] * p[1] + parent[i, 2] * p[2]
        origins[k] = origin
        _matmul3(parent, joint_rotations[k], fixed)
        c, s = np.cos(q[k]), np.sin(q[k])
        for i in range(3):  # fixed · Rz(q_k)
            rotations[k, i, 0] = fixed[i, 0] * c + fixed[i, 1] * s
            rotations[k, i, 1] = -fixed[i, 0] * s + fixed[i, 1] * c
            rotations[k, i, 2] = fixed[i, 2]
        parent = rotations[k]
    return rotations, origins


@jit
def body_inertias(rotations, origins, masses, coms, inertias):
    """Each body's spatial inertia about the world's origin as (m (n,), h = m c (n, 3),
    Ī = I_c + m(|c|² 1 − c cᵀ) (n, 3, 3)), from its mass, centre of mass (its frame) and
    rotational inertia about the centre (its frame): I [ω; v] = [Ī ω + h × v; m v − h × ω]."""
    n = masses.size
    first = np.empty((n, 3))
    about_origin = np.empty((n, 3, 3))
    RI = np.empty((3, 3))
    c = np.empty(3)
    for k in range(n):
        R, m, b = rotations[k], masses[k], coms[k]
        for i in range(3):
            c[i] = origins[k, i] + R[i, 0] * b[0] + R[i, 1] * b[1] + R[i, 2] * b[2]
        _matmul3(R, inertias[k], RI)
        cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        for i in range(3):
            first[k, i] = m * c[i]
            for j in range(3):
                value = RI[i, 0] * R[j, 0] + RI[i, 1] * R[j, 1] + RI[i, 2] * R[j, 2]
                about_origin[k, i, j] = value - m * c[i] * c[j] + (m * cc if i == j else 0.0)
    return first, about_origin


@jit
def _cross_add(a, b, out, sign):
    """out += sign (a × b) for 3-vectors."""
    out[0] += sign * (a[1] * b[2] - a[2] * b[1])
    out[1] += sign * (a[2] * b[0] - a[0] * b[2])
    out[2] += sign * (a[0] * b[1] - a[1] * b[0])


@jit
def _inertia_times(m, h, about_origin, motion, out):
    """out = I motion (a force), for I of (m, h, Ī) (body_inertias)."""
    w, v = motion[:3], motion[3:]
    for i in range(3):
        out[i] = about_origin[i, 0] * w[0] + about_origin[i, 1] * w[1] + about_origin[i, 2] * w[2]
        out[3 + i] = m * v[i]
    _cross_add(h, v, out[:3], 1.0)
    _cross_add(h, w, out[3:], -1.0)


@jit
def joint_screws(rotations, origins):
    """(n, 6): S_k = [z_k; o_k × z_k]."""
    n = origins.shape[0]
    screws = np.zeros((n, 6))
    for k in range(n):
        for i in range(3):
            screws[k, i] = rotations[k, i, 2]
        _cross_add(origins[k], screws[k, :3], screws[k, 3:], 1.0)
    return screws


@jit
def mass_matrix_from(screws, masses, first, about_origin):
    """M (n × n) by CRBA over the serial chain."""
    n = screws.shape[0]
    M = np.empty((n, n))
    m, h, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
    column = np.empty(6)
    for k in range(n - 1, -1, -1):
        m += masses[k]
        for i in range(3):
            h[i] += first[k, i]
            for j in range(3):
                inertia[i, j] += about_origin[k, i, j]
        _inertia_times(m, h, inertia, screws[k], column)
        for i in range(k + 1):
            value = 0.0
            for j in range(6):
                value += screws[i, j] * column[j]
            M[i, k] = value
            M[k, i] = value
    return M


@jit
def inverse_dynamics_from(screws, masses, first, about_origin, qdot, qddot,
                          base_acceleration):
    """τ = Σ S_kᵀ F (RNEA, module docstring) for the chain's screws and inertias."""
    n = screws.shape[0]
    forces = np.empty((n, 6))
    twist = np.zeros(6)
    acceleration = base_acceleration.copy()
    joint_motion = np.empty(6)
    momentum = np.empty(6)
    for k in range(n):
        for j in range(6):
            joint_motion[j] = screws[k, j] * qdot[k]
            twist[j] += joint_motion[j]
            acceleration[j] += screws[k, j] * qddot[k]
        w, v = twist[:3], twist[3:]
        _cross_add(w, joint_motion[:3], acceleration[:3], 1.0)  # V_k ×ₘ S_k q̇_k
        _cross_add(w, joint_motion[3:], acceleration[3:], 1.0)
        _cross_add(v, joint_motion[:3], acceleration[3:], 1.0)
        _inertia_times(masses[k], first[k], about_origin[k], acceleration, forces[k])
        _inertia_times(masses[k], first[k], about_origin[k], twist, momentum)
        _cross_add(w, momentum[:3], forces[k, :3], 1.0)  # V_k ×* I_k V_k
        _cross_add(v, momentum[3:], forces[k, :3], 1.0)
        _cross_add(w, momentum[3:], forces[k, 3:], 1.0)
    tau = np.empty(n)
    total = np.zeros(6)
    for k in range(n - 1, -1, -1):
        value = 0.0
        for j in range(6):
            total[j] += forces[k, j]
            value += screws[k, j] * total[j]
        tau[k] = value
    return tau


@jit
def chain_dynamics(q, qdot, base_rotation, base_translation, joint_rotations,
                   joint_translations, masses, coms, inertias, gravity):
    """(M, C(q, q̇)q̇, τ_g) of the chain at [q; q̇]."""
    rotations, origins = body_frames(q, base_rotation, base_translation, joint_rotations,
                                     joint_translations)
    screws = joint_screws(rotations, origins)
    first, about_origin = body_inertias(rotations, origins, masses, coms, inertias)
    zero = np.zeros(q.size)
    bias = inverse_dynamics_from(screws, masses, first, about_origin, qdot, zero, np.zeros(6))
    fall = np.zeros(6)
    fall[3:] = -gravity
    tau_g = -inverse_dynamics_from(screws, masses, first, about_origin, zero, zero, fall)
    return mass_matrix_from(screws, masses, first, about_origin), bias, tau_g
