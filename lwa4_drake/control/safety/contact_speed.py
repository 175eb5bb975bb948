"""Power and force limiting as barrier rows of the safety filter (compiled; ISO/TS 15066:2016
Annex A, SPEC §11).

Per (link, body part) pair within the activation distance, the robot's own speed towards the
part, −n̂ᵀJ_c q̇ = −(J_cᵀn̂)·q̇ (n̂ from the part towards the link), is bounded by the part's
region's permissible speed

    v_max = min(F / √(μ k), cap),   μ = (1/m_H + 1/m_R)⁻¹,   m_R = 1 / (n̂ᵀ J_c M⁻¹ J_cᵀ n̂),

F the region's force (2F where a transient contact is permitted), k its spring constant, m_H
its effective mass (Table A.2, person/contact_limits.py keeps the table and the same formula
for the metrics; a test holds the two equal), and m_R the robot's effective mass at the
critical point along n̂, from its own dynamics at this tick (the tool's mass, and a payload's,
are in M and J_c: the plant's last body carries them). `cap` bounds regions where no contact
is permissible (the face, skull and forehead) by a feeding speed instead. Inside the
clearance d_s the bound is 0: the robot may not move towards the part at all. So that the
bound has no step at d_s (a step no bounded torque can follow: the robot would cross d_s at
v_max and only then brake), it falls to 0 over the last stretch before d_s at
CLEARANCE_SLOPE: v = min(ρ · v_max, CLEARANCE_SLOPE · (d − d_s)); by its
own motion the robot then nears d_s no faster than exponentially, and never crosses it.

So that the robot is no faster than v_max when it reaches the activation distance d_a, the
bound starts LEAD_DISTANCE_M before it and falls to v_max there:
v = ρ · v_max + κ max(0, d − d_a) with κ = LEAD_SLOPE (1/s); the target ρ
(safety.pfl_speed_target, CONTACT_SPEED_TARGET by default) is below 1 so that the 1 ms hold
stays within v_max, and lower on an arm whose model is not exact (an acceleration error ε
along the row leaves ε/k_v of speed: the `real_arm` preset). The row is a first-order barrier on
b = v + (J_cᵀn̂)·q̇ >= 0 with the filter's speed gain k_v: ḃ + k_v b >= 0,
ḃ = (J_cᵀn̂)·q̈ + d/dt(J_cᵀn̂)·q̇ + v̇, v̇ = κ ḋ (outside d_a) or CLEARANCE_SLOPE · ḋ (near
d_s) (v_max's own rate neglected: m_R changes with the posture only).

On a perceived scene the rows hold on the truth, not on what the camera sees. The tracker
bounds each tracked point's error by the pair's margin m (perception/tracker.py), so the true
distance is at least d − m, and the true normal lies within the angle θ, sin θ = m / (d + R),
of the seen one (R the two radii: d + R is the distance between the axes' closest points,
and moving the part's point by m turns the line between them by at most that). The robot's
true speed towards the part, −n̂ᵀv_c over every such n̂, is then at most
−n̂ᵀv_c + sin θ |v_c⊥|, v_c⊥ the link point's velocity across the seen n̂. The true
critical point lies off the seen one along the link's axis ê by Δs <= min(g m, L): the
closest point of a line moves by at most the offset of a point (g = 1, a sphere) or m/sin φ
for a segment at φ to ê, and stays on the link's segment of length L. The link point there
moves faster towards the part by at most Δs |ω × ê|, ω the link's angular velocity. So
every bound is taken at d − m (the activation test, the lead, the clearance's ramp: d_s + m
is the pair's held clearance already) and lowered by sin θ |v_c⊥| + min(g m, L) |ω × ê|
(their rates neglected: a tick's lag). With m = 0 the rows are those above, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

from lwa4_drake.common.jit import jit
from lwa4_drake.common.linalg import dot

#: The fraction of v_max the rows aim at by default (the hold lets the speed pass a row a
#: little).
CONTACT_SPEED_TARGET = 0.95
#: The bound's lead before the activation distance (m) and its slope there (1/s): at the lead's
#: start it allows v_max + 0.1 m/s, so a spoon at the feeding speed of 0.15 m/s is slowed to
#: the face's 0.06 m/s at a deceleration of at most κ·0.15 = 0.3 m/s².
LEAD_DISTANCE_M = 0.05
LEAD_SLOPE = 2.0
#: The bound's slope (1/s) over its last stretch before d_s: 0.1 m/s at 10 mm from d_s, so
#: the face's 0.057 m/s holds down to 5.7 mm from it and a hand's 0.4 m/s down to 40 mm.
CLEARANCE_SLOPE = 10.0
#: Columns of a pair's region row: [F (N; inf: no row), k (N/m), m_H (kg), cap (m/s)].
REGION_FIELDS = 4


@jit
def permissible_contact_speed(force, spring, body_mass, cap, robot_mass):
    """v_max = min(F / √(μ k), cap) (m/s), μ = (1/m_H + 1/m_R)⁻¹ (Annex A)."""
    mu = 1.0 / (1.0 / body_mass + 1.0 / robot_mass)
    return min(force / math.sqrt(mu * spring), cap)


@jit
def robot_effective_mass(factor, JTu):
    """m_R = 1 / (n̂ᵀ J_c M⁻¹ J_cᵀ n̂) = 1 / |L⁻¹ J_cᵀn̂|² (kg) of J_cᵀn̂ = JTu, `factor` the
    Cholesky factor L of M = L Lᵀ (one a tick for all pairs); inf where no joint moves it."""
    n = JTu.size
    y = np.empty(n)
    mobility = 0.0
    for i in range(n):  # forward substitution L y = J_cᵀn̂
        value = JTu[i]
        for j in range(i):
            value -= factor[i, j] * y[j]
        y[i] = value / factor[i, i]
        mobility += y[i] * y[i]
    return 1.0 / mobility if mobility > 0.0 else np.inf


@jit
def contact_speed_rows(C, d, r, M, acc, qdot, active, JTu, robot_drift, distance,
                       distance_rate, clearances, grip, min_grip, activation, gain, regions,
                       touching, no_contact, margins, radii, across, target):
    """One row per pair with a region (finite F), within `activation` + LEAD_DISTANCE_M and
    with a grip (|J_cᵀn̂| > min_grip), aiming at `target` · v_max, on the active joints' Δ;
    marks `no_contact` the rows of regions that permit no contact (a finite cap), and
    `touching` the rows of pairs in contact (d < 0); returns the next free row. `margins`, `radii` and `across`
    (p × 3, geometry/critical_points_kernels.py) make the rows hold on the truth (module
    docstring)."""
    factor = np.zeros((0, 0))  # M's Cholesky factor, at the first pair that needs it
    for k in range(regions.shape[0]):
        # the least true distance (margins[k] of the held clearances[k] is the tracker's)
        nearest = distance[k] - margins[k]
        if nearest >= activation + LEAD_DISTANCE_M or not np.isfinite(regions[k, 0]) \
                or grip[k] <= min_grip:
            continue
        bound, bound_rate = 0.0, 0.0
        if distance[k] >= clearances[k]:
            if factor.size == 0:
                factor = np.linalg.cholesky(M)
            bound = target * permissible_contact_speed(
                regions[k, 0], regions[k, 1], regions[k, 2], regions[k, 3],
                robot_effective_mass(factor, JTu[k]))
            near = CLEARANCE_SLOPE * (distance[k] - clearances[k])
            if near < bound:
                bound, bound_rate = near, CLEARANCE_SLOPE * distance_rate[k]
        if nearest > activation:
            bound += LEAD_SLOPE * (nearest - activation)
            bound_rate += LEAD_SLOPE * distance_rate[k]
        if margins[k] > 0.0:  # every normal and critical point the true geometry may have
            axes = max(distance[k] + radii[k], margins[k])
            bound -= (margins[k] / axes) * across[k, 0] + min(margins[k] * across[k, 1],
                                                               across[k, 2])
        for c in range(active.size):
            C[r, c] = JTu[k, active[c]]
        d[r] = -(dot(JTu[k], acc) + robot_drift[k] + bound_rate
                 + gain * (dot(JTu[k], qdot) + bound))
        touching[r] = distance[k] < 0.0
        no_contact[r] = np.isfinite(regions[k, 3])
        r += 1
    return r
