"""Critical points and J_cᵀû with its rate, per (link, obstacle) pair (compiled).

Input per pair: Drake's exact signed distance (for a static sphere), the
link's axis a + s·e, the segment z0 -> z1 along its body's z axis (a = o_b + z0·z_b,
e = (z1 − z0)·z_b, o_b the body's origin), and the
obstacle's axis segment b + t·f with its radius: a sphere has f = 0 (the
paper's obstacles), a capsule f ≠ 0 (a body part of the person). Each
obstacle row of `motion` is [b, b + f, their velocities, their accelerations]
in the world, so an obstacle may move: o = b + t f is affine in (b, f) at a
fixed t, so the velocity and acceleration of its point at t interpolate those
of the ends, exactly.

* "capsule" model: (s, t) the closest points of the two segments (Ericson,
  Real-Time Collision Detection, §5.1.9), where Drake's witness points lie;
  d Drake's distance for a static sphere (s = clamp((b − a)·e/|e|², 0, 1)),
  and for a moving obstacle (a body part) the closed form |c − o| − r_link −
  r_obstacle, exact: Drake's capsule–capsule distance is FCL's iterative GJK,
  measured 0.2 mm off at 0.18 m and 0.7 mm at 0.37 m, and asking it for a
  person's 48 pairs costs 180 µs a tick (tests/test_moving_obstacles.py).
* "line" model (the paper's, drawback 2; point and sphere obstacles only):
  s = (b − a)·e/|e|², unclamped, and d = |c − o| − r_link − r_obstacle.

c = a + s e, o = b + t f, û = (c − o)/|c − o| (from the obstacle to the link;
for a point obstacle on the axis a fixed unit vector perpendicular to the link).

J_cᵀû is a screw–wrench product: with the wrench w = [c × û, û],
(z_j × (c − o_j))·û = z_j·(c × û) + m_j·û, so no point Jacobian is formed.
Its rate is the product rule d/dt(S w) = Ṡ w + S ẇ, ẇ = [ċ × û + c × u̇, u̇],
where ċ = v_c + ṡ e includes the critical point sliding along the axis,
ȯ = v_o + ṫ f the obstacle's point sliding along its own, and
u̇ = (I − ûûᵀ)(ċ − ȯ)/|c − o| the normal's rate. (ṡ, ṫ) follow from
differentiating the closest-point conditions (c − o)·e = 0, (c − o)·f = 0 for
the coordinates that are not clamped. With the moving obstacle (SPEC §7):

    ḋ = û·(v_c − v_o) = (J_cᵀû)·q̇ − û·v_o
    d̈ = (J_cᵀû)·q̈ + d/dt(J_cᵀû)·q̇ − û·(a_o + ṫ ḟ) − u̇·v_o,

the last two terms the obstacle's "drift" of ḧ, and û·v_o the speed at which
the obstacle's point approaches the link (positive approaching).
"""

from __future__ import annotations

import math

import numpy as np

from lwa4_drake.common.jit import jit
from lwa4_drake.robot.kinematics_kernels import dot3

#: Below this centre-to-axis distance (m) the direction û is taken from the fallback.
DIRECTION_EPSILON_M = 1e-9
#: Smallest centre-to-axis distance (m) used in u̇; guards a point obstacle on the axis.
RATE_DISTANCE_FLOOR_M = 1e-6
#: An obstacle segment shorter than this (m²: |f|²) is a sphere; |e × f|² below it, parallel.
SEGMENT_EPSILON = 1e-12
#: Below this sin² of the angle between link and obstacle axes, the closest points' sliding
#: rates are not used for t (held): they grow as 1/angle² (at 1e-3 rad, d̈ ~ 5e3 m/s²) and
#: hold for far less than a control period; the distance itself stays well conditioned.
PARALLEL_SIN2 = 1e-4


# 3-vectors as tuples of floats: values on the stack, where arrays would be allocated a pair.

@jit
def _at(array, i, first):
    """array[i, first:first + 3] as a 3-tuple."""
    return array[i, first], array[i, first + 1], array[i, first + 2]


@jit
def _plus(a, s, b):
    """a + s b."""
    return a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]


@jit
def _minus(a, b):
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


@jit
def _times(s, a):
    return s * a[0], s * a[1], s * a[2]


@jit
def _over(a, s):
    return a[0] / s, a[1] / s, a[2] / s


@jit
def _cross(a, b):
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


@jit
def _add(a, b):
    return a[0] + b[0], a[1] + b[1], a[2] + b[2]


@jit
def perpendicular_unit(e):
    """A fixed unit vector perpendicular to e (the direction fallback)."""
    e_hat = _over(e, math.sqrt(dot3(e, e)))
    helper = (1.0, 0.0, 0.0) if abs(e_hat[0]) < 0.9 else (0.0, 1.0, 0.0)
    u = _minus(helper, _times(dot3(helper, e_hat), e_hat))
    return _over(u, math.sqrt(dot3(u, u)))


@jit
def closest_parameters(a, e, b, f, line_model):
    """(s, t, s free, t free): the closest points a + s e, b + t f of the two segments (the
    link's line for `line_model`, where f = 0), and which of s, t are not clamped."""
    E = dot3(f, f)
    if E <= SEGMENT_EPSILON:  # a sphere (the only obstacle of the line model)
        A = dot3(e, e)
        s = dot3(_minus(b, a), e) / A
        if line_model:
            return s, 0.0, True, False
        s = min(max(s, 0.0), 1.0)
        return s, 0.0, 0.0 < s < 1.0, False
    r = _minus(a, b)
    A, B, C, F = dot3(e, e), dot3(e, f), dot3(e, r), dot3(f, r)
    denominator = A * E - B * B
    s = min(max((B * F - C * E) / denominator, 0.0), 1.0) if denominator > SEGMENT_EPSILON * A * E \
        else 0.0
    t = (B * s + F) / E
    if t < 0.0:
        t, s = 0.0, min(max(-C / A, 0.0), 1.0)
    elif t > 1.0:
        t, s = 1.0, min(max((B - C) / A, 0.0), 1.0)
    return s, t, 0.0 < s < 1.0, 0.0 < t < 1.0


@jit
def critical_points(capsule_distance, body, start, extent, link_radius, obstacle_of_pair,
                    obstacle_radius, motion, from_drake, line_model, origins, screws, rates,
                    twists):
    """Per pair k: (d (p,), û (p,3), nearest link surface point (p,3), J_cᵀû (p,n),
    d/dt J_cᵀû (p,n), ḋ (p,), û·v_o (p,), the obstacle's drift of ḧ (p,), the link's speeds
    that an error in c and û can expose (p, 3): [|v_c − û(û·v_c)|, the link point's speed
    across û; |ω × ê| g and |ω × ê| L, how fast a shift of c along the link's axis ê changes
    v_c per metre the obstacle is off (g = 1 for a sphere, 1/sin φ for a segment at φ to ê)
    and at most (L the link's segment length)]) in the chosen distance model; `motion` (m, 18)
    per obstacle, `obstacle_of_pair` indexes it; `capsule_distance[k]` is Drake's where
    `from_drake[k]` (else unused)."""
    p, n = capsule_distance.size, screws.shape[0]
    distance = np.empty(p)
    direction = np.empty((p, 3))
    surface = np.empty((p, 3))
    JTu = np.zeros((p, n))
    JTu_rate = np.zeros((p, n))
    d_rate = np.empty(p)
    obstacle_rate = np.empty(p)
    obstacle_drift = np.empty(p)
    across = np.empty((p, 3))
    for k in range(p):
        bd, j = body[k], obstacle_of_pair[k]
        z = _at(screws, bd, 0)
        a = _plus(_at(origins, bd, 0), start[k], z)
        e = _times(extent[k], z)
        b = _at(motion, j, 0)
        f = _minus(_at(motion, j, 3), b)
        s, t, s_free, t_free = closest_parameters(a, e, b, f, line_model)
        c = _plus(a, s, e)
        o = _plus(b, t, f)
        offset = _minus(c, o)
        centre_distance = math.sqrt(dot3(offset, offset))
        if from_drake[k] and not line_model:
            distance[k] = capsule_distance[k]
        else:
            distance[k] = centre_distance - link_radius[k] - obstacle_radius[j]
        u = _over(offset, max(centre_distance, DIRECTION_EPSILON_M))
        if centre_distance < DIRECTION_EPSILON_M or not abs(dot3(u, u) - 1.0) < 1e-6:
            u = perpendicular_unit(e)
        surface_point = _minus(c, _times(link_radius[k], u))
        for i in range(3):
            direction[k, i] = u[i]
            surface[k, i] = surface_point[i]

        omega, v0 = _at(twists, bd, 0), _at(twists, bd, 3)
        c_rate = _add(_cross(omega, c), v0)  # velocity of the material point at c
        e_rate = _cross(omega, e)
        b_rate = _at(motion, j, 6)
        f_rate = _minus(_at(motion, j, 9), b_rate)
        o_rate = _plus(b_rate, t, f_rate)  # velocity of the obstacle's material point at o
        a_start = _at(motion, j, 12)
        o_accel = _plus(a_start, t, _minus(_at(motion, j, 15), a_start))
        relative = _minus(c_rate, o_rate)
        s_rate = t_rate = 0.0
        if s_free and t_free:
            A, B, E = dot3(e, e), dot3(e, f), dot3(f, f)
            g1 = -(dot3(e_rate, offset) + dot3(e, relative))
            g2 = -(dot3(f_rate, offset) + dot3(f, relative))
            determinant = B * B - A * E
            if -determinant > PARALLEL_SIN2 * A * E:
                s_rate = (-E * g1 + B * g2) / determinant
                t_rate = (A * g2 - B * g1) / determinant
            else:  # nearly parallel: hold t, let s follow (see PARALLEL_SIN2)
                s_rate = g1 / A
        elif s_free:
            s_rate = -(dot3(e_rate, offset) + dot3(e, relative)) / dot3(e, e)
        elif t_free:
            t_rate = (dot3(f_rate, offset) + dot3(f, relative)) / dot3(f, f)
        c_full = _plus(c_rate, s_rate, e)  # ċ, sliding included
        w_rate = _minus(c_full, _plus(o_rate, t_rate, f))  # ċ − ȯ
        u_rate = _over(_minus(w_rate, _times(dot3(u, w_rate), u)),
                       max(centre_distance, RATE_DISTANCE_FLOOR_M))
        moment = _cross(c, u)
        moment_rate = _add(_cross(c_full, u), _cross(c, u_rate))
        for i in range(bd + 1):
            z_i, m_i = _at(screws, i, 0), _at(screws, i, 3)
            JTu[k, i] = dot3(z_i, moment) + dot3(m_i, u)
            JTu_rate[k, i] = (dot3(z_i, moment_rate) + dot3(m_i, u_rate)
                              + dot3(_at(rates, i, 0), moment) + dot3(_at(rates, i, 3), u))
        d_rate[k] = dot3(u, relative)
        obstacle_rate[k] = dot3(u, o_rate)
        obstacle_drift[k] = -(dot3(u, _plus(o_accel, t_rate, f_rate)) + dot3(u_rate, o_rate))
        normal_speed = dot3(u, c_rate)
        across[k, 0] = math.sqrt(max(dot3(c_rate, c_rate) - normal_speed * normal_speed, 0.0))
        # a shift of c along ê by Δs changes v_c by Δs (ω × ê): Δs <= g·(the obstacle's
        # offset), the closest point of a line to a point (g = 1) or to a line at φ (1/sin φ)
        spin = math.sqrt(dot3(e_rate, e_rate)) / max(extent[k], DIRECTION_EPSILON_M)
        gain = 1.0
        if dot3(f, f) > DIRECTION_EPSILON_M ** 2 and extent[k] > DIRECTION_EPSILON_M:
            sine = _cross(e, f)
            sine_norm = math.sqrt(dot3(sine, sine) / (dot3(e, e) * dot3(f, f)))
            gain = 1.0 / max(sine_norm, 1e-9)
        across[k, 1] = spin * gain
        across[k, 2] = spin * extent[k]
    return (distance, direction, surface, JTu, JTu_rate, d_rate, obstacle_rate,
            obstacle_drift, across)
