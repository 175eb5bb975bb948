"""Kinematics of the seated body's tree of revolute joints, with exact rates (compiled).

Body 0 is the seat, fixed in the world at (R_0, p_0). Joint j turns body j + 1
about the unit axis â_j, fixed in its parent body p(j), through the joint
origin o_j, also fixed in the parent (at r_j in the parent's frame), by the
pose coordinate θ_c(j). Bodies come after their parents. For each body, from
its parent's pose (R, o), angular velocity ω, angular acceleration α and its
origin's velocity and acceleration (v, a):

    o_j = o + R r_j,    d = o_j − o,    a_w = R â_j
    v_j = v + ω × d,    a_j = a + α × d + ω × (ω × d)
    ω_j = ω + θ̇ a_w,    α_j = α + θ̈ a_w + θ̇ ω × a_w     (ȧ_w = ω × a_w)
    R_j = R Rot(â_j, θ)

and a point fixed at r in body b is x = o_b + R_b r, with ẋ = v_b + ω_b × (x − o_b)
and ẍ = a_b + α_b × (x − o_b) + ω_b × (ω_b × (x − o_b)): the exact time
derivatives along any θ(t) with the given θ̇, θ̈ (no finite differences).
Written in scalars, as robot/kinematics_kernels.py; the same recursion as there
(its screws m_j are o_j × a_w), but for a tree and with accelerations.
"""

from __future__ import annotations

import math

import numpy as np

from lwa4_drake.common.jit import jit

#: Columns of a state row: position, velocity, acceleration.
STATE_SIZE = 9


@jit
def body_states(q, qd, qdd, seat_rotation, seat_translation, parent, coord, axis, origin):
    """Every body's (R (B,3,3), o (B,3), ω (B,3), α (B,3), v (B,3), a (B,3)); B = joints + 1."""
    nb = parent.size + 1
    R = np.zeros((nb, 3, 3))
    o = np.zeros((nb, 3))
    w = np.zeros((nb, 3))
    al = np.zeros((nb, 3))
    v = np.zeros((nb, 3))
    a = np.zeros((nb, 3))
    for i in range(3):
        o[0, i] = seat_translation[i]
        for k in range(3):
            R[0, i, k] = seat_rotation[i, k]
    for j in range(parent.size):
        b, p, c = j + 1, parent[j], coord[j]
        th, thd, thdd = q[c], qd[c], qdd[c]
        ux, uy, uz = axis[j, 0], axis[j, 1], axis[j, 2]
        # the axis in the world
        aw0 = R[p, 0, 0] * ux + R[p, 0, 1] * uy + R[p, 0, 2] * uz
        aw1 = R[p, 1, 0] * ux + R[p, 1, 1] * uy + R[p, 1, 2] * uz
        aw2 = R[p, 2, 0] * ux + R[p, 2, 1] * uy + R[p, 2, 2] * uz
        # the joint's origin: a point fixed in the parent
        x = transport(R, o, w, al, v, a, p, origin[j])
        for i in range(3):
            o[b, i], v[b, i], a[b, i] = x[i], x[3 + i], x[6 + i]
        w0, w1, w2 = w[p, 0], w[p, 1], w[p, 2]
        l0, l1, l2 = al[p, 0], al[p, 1], al[p, 2]
        w[b, 0], w[b, 1], w[b, 2] = w0 + thd * aw0, w1 + thd * aw1, w2 + thd * aw2
        al[b, 0] = l0 + thdd * aw0 + thd * (w1 * aw2 - w2 * aw1)
        al[b, 1] = l1 + thdd * aw1 + thd * (w2 * aw0 - w0 * aw2)
        al[b, 2] = l2 + thdd * aw2 + thd * (w0 * aw1 - w1 * aw0)
        # R_b = R_p Rot(u, θ), Rot = cI + s[u]× + (1 − c)uuᵀ (Rodrigues)
        cs, sn = math.cos(th), math.sin(th)
        t = 1.0 - cs
        r00, r01, r02 = cs + t * ux * ux, t * ux * uy - sn * uz, t * ux * uz + sn * uy
        r10, r11, r12 = t * ux * uy + sn * uz, cs + t * uy * uy, t * uy * uz - sn * ux
        r20, r21, r22 = t * ux * uz - sn * uy, t * uy * uz + sn * ux, cs + t * uz * uz
        for i in range(3):
            p0, p1, p2 = R[p, i, 0], R[p, i, 1], R[p, i, 2]
            R[b, i, 0] = p0 * r00 + p1 * r10 + p2 * r20
            R[b, i, 1] = p0 * r01 + p1 * r11 + p2 * r21
            R[b, i, 2] = p0 * r02 + p1 * r12 + p2 * r22
    return R, o, w, al, v, a


@jit
def transport(R, o, w, al, v, a, b, r):
    """The world position, velocity and acceleration (9 scalars) of the point r fixed in
    body b: x = o_b + R_b r, ẋ = v_b + ω_b × d, ẍ = a_b + α_b × d + ω_b × (ω_b × d), d = R_b r."""
    d0 = R[b, 0, 0] * r[0] + R[b, 0, 1] * r[1] + R[b, 0, 2] * r[2]
    d1 = R[b, 1, 0] * r[0] + R[b, 1, 1] * r[1] + R[b, 1, 2] * r[2]
    d2 = R[b, 2, 0] * r[0] + R[b, 2, 1] * r[1] + R[b, 2, 2] * r[2]
    w0, w1, w2 = w[b, 0], w[b, 1], w[b, 2]
    l0, l1, l2 = al[b, 0], al[b, 1], al[b, 2]
    c0, c1, c2 = w1 * d2 - w2 * d1, w2 * d0 - w0 * d2, w0 * d1 - w1 * d0  # ω × d
    return (o[b, 0] + d0, o[b, 1] + d1, o[b, 2] + d2,
            v[b, 0] + c0, v[b, 1] + c1, v[b, 2] + c2,
            a[b, 0] + (l1 * d2 - l2 * d1) + (w1 * c2 - w2 * c1),
            a[b, 1] + (l2 * d0 - l0 * d2) + (w2 * c0 - w0 * c2),
            a[b, 2] + (l0 * d1 - l1 * d0) + (w0 * c1 - w1 * c0))


@jit
def point_state(R, o, w, al, v, a, b, r, out, row, col):
    """Write the world position, velocity, acceleration of the point r fixed in body b into
    out[row, col:col+3], out[row, col+3:col+6], out[row, col+6:col+9]."""
    x = transport(R, o, w, al, v, a, b, r)
    for i in range(STATE_SIZE):
        out[row, col + i] = x[i]


@jit
def segment_states(q, qd, qdd, seat_rotation, seat_translation, parent, coord, axis, origin,
                   part_body, part_start, part_end):
    """Rows [start, end, start velocity, end velocity, start acceleration, end acceleration]
    (m, 18) in the world of the parts' axis segments (start, end fixed in body part_body)."""
    R, o, w, al, v, a = body_states(q, qd, qdd, seat_rotation, seat_translation, parent, coord,
                                    axis, origin)
    m = part_body.size
    tmp = np.empty((2, STATE_SIZE))
    out = np.empty((m, 18))
    for k in range(m):
        b = part_body[k]
        point_state(R, o, w, al, v, a, b, part_start[k], tmp, 0, 0)
        point_state(R, o, w, al, v, a, b, part_end[k], tmp, 1, 0)
        for i in range(3):
            out[k, i] = tmp[0, i]
            out[k, 3 + i] = tmp[1, i]
            out[k, 6 + i] = tmp[0, 3 + i]
            out[k, 9 + i] = tmp[1, 3 + i]
            out[k, 12 + i] = tmp[0, 6 + i]
            out[k, 15 + i] = tmp[1, 6 + i]
    return out


@jit
def fixed_point_states(q, qd, qdd, seat_rotation, seat_translation, parent, coord, axis, origin,
                       point_body, point_local):
    """(P, 9) rows [position, velocity, acceleration] in the world of points fixed in bodies."""
    R, o, w, al, v, a = body_states(q, qd, qdd, seat_rotation, seat_translation, parent, coord,
                                    axis, origin)
    out = np.empty((point_body.size, STATE_SIZE))
    for k in range(point_body.size):
        point_state(R, o, w, al, v, a, point_body[k], point_local[k], out, k, 0)
    return out


@jit
def part_frames(q, seat_rotation, seat_translation, parent, coord, axis, origin, part_body,
                part_rotation, part_center):
    """World rotations (m,3,3) and origins (m,3) of frames fixed in the parts' bodies at
    (part_rotation, part_center) in the body's frame."""
    zero = np.zeros(q.size)
    R, o = body_states(q, zero, zero, seat_rotation, seat_translation, parent, coord, axis,
                       origin)[:2]
    m = part_body.size
    rotations = np.empty((m, 3, 3))
    centers = np.empty((m, 3))
    for k in range(m):
        b = part_body[k]
        for i in range(3):
            centers[k, i] = o[b, i] + (R[b, i, 0] * part_center[k, 0]
                                       + R[b, i, 1] * part_center[k, 1]
                                       + R[b, i, 2] * part_center[k, 2])
            for j in range(3):
                rotations[k, i, j] = (R[b, i, 0] * part_rotation[k, 0, j]
                                      + R[b, i, 1] * part_rotation[k, 1, j]
                                      + R[b, i, 2] * part_rotation[k, 2, j])
    return rotations, centers


@jit
def peak_endpoint_speeds(Q, Qd, seat_rotation, seat_translation, parent, coord, axis, origin,
                         part_body, part_start, part_end):
    """For each sample k (rows of Q, Qd), the largest speed of any part's segment end."""
    zero = np.zeros(Q.shape[1])
    out = np.empty(Q.shape[0])
    for k in range(Q.shape[0]):
        seg = segment_states(Q[k], Qd[k], zero, seat_rotation, seat_translation, parent, coord,
                             axis, origin, part_body, part_start, part_end)
        best = 0.0
        for i in range(seg.shape[0]):
            s0 = seg[i, 6] * seg[i, 6] + seg[i, 7] * seg[i, 7] + seg[i, 8] * seg[i, 8]
            s1 = seg[i, 9] * seg[i, 9] + seg[i, 10] * seg[i, 10] + seg[i, 11] * seg[i, 11]
            best = max(best, s0, s1)
        out[k] = math.sqrt(best)
    return out
