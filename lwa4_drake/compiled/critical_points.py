"""Critical points and J_cᵀû with its rate, per (link, obstacle) pair (compiled).

Input per pair: Drake's exact signed distance, the link's axis a + s·e (a the
body origin o_b, e = length · z_b), the obstacle centre o.

* "capsule" model: s = clamp((o − a)·e/|e|², 0, 1), the axis point nearest the
  sphere's centre (where Drake's witness point lies), d Drake's distance.
* "line" model (the paper's, drawback 2): s = (o − a)·e/|e|², unclamped, and
  d = |c − o| − r_link − r_obstacle.

c = a + s e, û = (c − o)/|c − o| (from the obstacle to the link; for a point
obstacle on the axis a fixed unit vector perpendicular to the link).

J_cᵀû is a screw–wrench product: with the wrench w = [c × û, û],
(z_j × (c − o_j))·û = z_j·(c × û) + m_j·û, so no point Jacobian is formed.
Its rate is the product rule d/dt(S w) = Ṡ w + S ẇ, ẇ = [ċ × û + c × u̇, u̇],
where ċ = J_c q̇ + ṡ e includes the critical point sliding along the axis and
u̇ = (I − ûûᵀ) ċ / |c − o| the normal's rate. ḋ = û·J_c q̇ = (J_cᵀû)·q̇, and
d/dt (J_cᵀû) is exactly what the CBF's ḧ needs: ḧ = (J_cᵀû)·q̈ + d/dt(J_cᵀû)·q̇.
"""

from __future__ import annotations

import math

import numpy as np

from lwa4_drake.compiled import jit
from lwa4_drake.compiled.kinematics import cross3, dot3

#: Below this centre-to-axis distance (m) the direction û is taken from the fallback.
DIRECTION_EPSILON_M = 1e-9
#: Smallest centre-to-axis distance (m) used in u̇; guards a point obstacle on the axis.
RATE_DISTANCE_FLOOR_M = 1e-6


@jit
def perpendicular_unit(e: np.ndarray) -> np.ndarray:
    """A fixed unit vector perpendicular to e (the direction fallback)."""
    e_hat = e / math.sqrt(dot3(e, e))
    helper = np.array([1.0, 0.0, 0.0]) if abs(e_hat[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = helper - dot3(helper, e_hat) * e_hat
    return u / math.sqrt(dot3(u, u))


@jit
def critical_points(capsule_distance, body, length, link_radius, obstacle_radius,
                    centre, line_model, origins, screws, rates, twists):
    """Per pair k: (d (p,), û (p,3), nearest link surface point (p,3), J_cᵀû (p,n),
    d/dt J_cᵀû (p,n), ḋ (p,)) in the chosen distance model."""
    p, n = capsule_distance.size, screws.shape[0]
    distance = np.empty(p)
    direction = np.empty((p, 3))
    surface = np.empty((p, 3))
    JTu = np.zeros((p, n))
    JTu_rate = np.zeros((p, n))
    d_rate = np.empty(p)
    for k in range(p):
        b, o = body[k], centre[k]
        a = origins[b]
        e = length[k] * screws[b, :3]
        s = dot3(o - a, e) / length[k] ** 2
        sliding = True
        if not line_model:
            s = min(max(s, 0.0), 1.0)
            sliding = 0.0 < s < 1.0
        c = a + s * e
        offset = c - o
        centre_distance = math.sqrt(dot3(offset, offset))
        if line_model:
            distance[k] = centre_distance - link_radius[k] - obstacle_radius[k]
        else:
            distance[k] = capsule_distance[k]
        u = offset / max(centre_distance, DIRECTION_EPSILON_M)
        if centre_distance < DIRECTION_EPSILON_M or not abs(dot3(u, u) - 1.0) < 1e-6:
            u = perpendicular_unit(e)
        direction[k] = u
        surface[k] = c - link_radius[k] * u

        omega, v0 = twists[b, :3], twists[b, 3:]
        c_rate = cross3(omega, c) + v0  # velocity of the material point at c
        a_rate = cross3(omega, a) + v0
        e_rate = cross3(omega, e)
        s_rate = (dot3(o - a, e_rate) - dot3(a_rate, e)) / dot3(e, e) if sliding else 0.0
        w_rate = c_rate + s_rate * e  # ċ, sliding included
        u_rate = (w_rate - u * dot3(u, w_rate)) / max(centre_distance, RATE_DISTANCE_FLOOR_M)
        moment = cross3(c, u)
        moment_rate = cross3(w_rate, u) + cross3(c, u_rate)
        for j in range(b + 1):
            JTu[k, j] = dot3(screws[j, :3], moment) + dot3(screws[j, 3:], u)
            JTu_rate[k, j] = (dot3(screws[j, :3], moment_rate) + dot3(screws[j, 3:], u_rate)
                              + dot3(rates[j, :3], moment) + dot3(rates[j, 3:], u))
        d_rate[k] = dot3(u, c_rate)
    return distance, direction, surface, JTu, JTu_rate, d_rate
