"""The safety filter's barrier rows and its prioritised QP (compiled).

Decision variable: Δ = q̈ − q̈_nom on the active joints, q̈_nom the acceleration
eq. (11) commands. The plant really accelerates by q̈ + δ, δ = M⁻¹(N_law − N)
(zero when the law compensates the full N), so every row is written on that;
whether to act at all is judged on the τ_nom the plant would apply, clipped at
the efforts.

* Clearance, per (link, obstacle) pair with d < activation distance, on the
  exact capsules: h = d − d_s (d_s per pair), ḣ = n̂ᵀ(J_c q̇ − v_o),
  ḧ = (J_cᵀn̂)·q̈ + d/dt(J_cᵀn̂)·q̇ − n̂ᵀ(a_o + ṫḟ) − ṅᵀv_o (the normal's and the sliding
  points' rates included; v_o, a_o of a moving obstacle's critical point, zero for
  a static one: geometry/critical_points_kernels.py), and the exponential CBF
  ḧ + k₁ḣ + k₀h >= 0. A row no joint can
  change (|J_cᵀn̂| ~ 0, e.g. the vertical link 1 against joint 1) is left out
  of the QP; if it is violated, it is counted as unreachable.
* Contact speed (power and force limiting, ISO/TS 15066 Annex A; contact_speed.py): with
  body regions, per (link, body part) pair within the activation distance, the robot's own
  speed towards the part is at most the region's permissible speed (0 inside d_s; the
  bound starts a little before the activation distance, falling to it there). A
  violated row makes the filter act; the rows rank with the clearance rows. Stage 4
  softens the clearance rows and the contact speed rows of parts in contact (d < 0), these
  at CONTACT_WEIGHT_FACTOR times the clearance rows' weight, and holds the others: the
  robot does not move towards a part it is not touching even where a clearance is lost.
  If that fails, the rows of the parts that permit a transient contact are softened too,
  and the face's (a region where none is permitted: a finite cap) still held; only if
  that fails as well are all contact speed rows softened. (Escaping a hand inside link 3,
  one adversarial scene's arm once ran towards the head at 1.8× the face's cap, its rows
  softened with the hand's.)
* Torque: |τ_nom + M Δ| <= τ_max (the URDF efforts; Drake's plant clips there).
* Joint speed: d/dt(v_max ∓ q̇) + k_v (v_max ∓ q̇) >= 0, with v_max the URDF's
  limits (`use_speed_limits`: a violated row makes the filter act) or else a
  bound on the speed the filter's own motion may reach (the rows take part
  only once a clearance row makes it act). Without that bound, a pinch between
  two obstacles that the self-motion can only escape by spinning a light
  wrist joint is "feasible" at 30 rad/s and more; with it, the task yields.

Priority: clearance, then the task, then the null-space objective; with hard joint
limits (limits.py) the limits come first, and with a scaled path the task's schedule
gives way (δs) before the task leaves its path.
Stage 1 holds the task exactly (J Δ = 0: Δ = Z y, Z a basis of null(J)) and
changes the null-space motion as little as possible in the metric M + ρI (the
kinetic energy of the change, with an inertia floor ρ so that a light distal
joint, 9e-5 kg·m² for the LWA4's wrist roll, is not spun up because it is cheap);
stage 2 (if the task may yield) lets it go, min ΔᵀMΔ + w |JΔ|²; stage 3 drops
the speed rows (no speed row outranks the clearance; the torque rows stay, since
the plant clips there anyway). If the clearance
rows are not violated at Δ = 0 the filter is inactive and passes τ_nom on,
bit for bit. If no stage is feasible — a body part closing faster than the
arm can move away within its efforts — stage 4 violates the clearance rows as
little as it can: min ½ΔᵀHΔ + ½ w |σ|² with C Δ + σ >= d on the clearance
rows (w from VIOLATION_WEIGHTS, stiffest first; the softest, w = 1, still defends the
clearance where τ_nom would not), the torque and speed rows held (where the clearance is lost
anyway, the speed bound stays: an arm that cannot get away within its limits
should not flail beside the person either), in the null space unless the task
may yield.
Passing τ_nom there, as before, let the arm run on into the person. Only if that
QP fails too (the speed and torque rows at odds) does τ_nom pass (stage 5).
With hard limits there is no stage 3 (the URDF's speeds are never dropped), and if stage
4 fails the limit rows are softened too, at LIMIT_WEIGHT_FACTOR times the clearance's
weight (stage 6). Stages 4 to 6 are reported.
"""

from __future__ import annotations

import math

import numpy as np

from lwa4_drake.common.jit import jit
from lwa4_drake.common.linalg import dot, mm, mv
from lwa4_drake.control.objective.kernels import CLEARANCE_FIELDS
from lwa4_drake.control.safety.contact_speed import contact_speed_rows
from lwa4_drake.control.safety.limits import (
    joint_position_rows,
    joint_speed_rows,
    path_rows,
)
from lwa4_drake.control.safety.qp import OPTIMAL, solve_qp

(INACTIVE, NULL_SPACE, TASK_YIELDS, WITHOUT_SPEED_ROWS, LEAST_VIOLATION, PASSED_ON,
 LIMITS_SOFTENED) = range(7)
#: Stage 6 softens the joint limit rows too, at this many times the clearance rows' weight.
LIMIT_WEIGHT_FACTOR = 1e2
#: In stages 4 and 6 a contact speed row weighs this many times a clearance row: where the
#: clearance is lost anyway, not pushing into the person comes first.
CONTACT_WEIGHT_FACTOR = 1e2
#: The joint speed the hard speed rows aim at by default, as a fraction of the URDF's (SPEC
#: §10; `SafetySettings.speed_target`).
SPEED_TARGET = 0.98
#: w of stage 4, tried in turn: a clearance row's violation (m/s²)² against the change's
#: kinetic metric. The stiffest holds the clearance best (on the person campaign, 1e4 alone
#: let two runs diverge that 1e6 kept), but can leave the dual active set's iterate drifting
#: past its acceptance tolerance (23 % of random 8-row problems, measured with the weights in
#: the Hessian, before the slacks were scaled); a refused one is retried softer.
VIOLATION_WEIGHTS = (1e6, 1e4, 1e2, 1.0)
#: A barrier row shorter than this (relative to the largest) has no grip: dropped or infeasible.
GRIP_TOLERANCE = 1e-9


@jit
def _grip_stage(C, d, keep):
    """Rows of C, d (at `keep`) with a grip; (C, d, feasible): a violated grip-less row
    makes the stage infeasible, a satisfied one is left out."""
    norms = np.sqrt((C * C).sum(axis=1))
    reference = max(norms.max(), 1e-300) if norms.size else 1.0
    chosen = np.zeros(C.shape[0], dtype=np.bool_)
    for i in range(C.shape[0]):
        if not keep[i]:
            continue
        if norms[i] > GRIP_TOLERANCE * reference:
            chosen[i] = True
        elif d[i] > 0.0:
            return C[:0], d[:0], False
    return C[chosen], d[chosen], True


@jit
def _attempt(H, C, d, keep):
    """(solved, y) of min ½yᵀHy s.t. the kept rows of C y >= d, grip-less rows handled."""
    C_kept, d_kept, feasible = _grip_stage(C, d, keep)
    if not feasible:
        return False, np.zeros(H.shape[0])
    y, status, _ = solve_qp(H, C_kept, d_kept)
    return status == OPTIMAL, y


@jit
def _violated_by_nominal(C, d, start, stop, na, shortfall):
    """How many of the rows start..stop the clipped τ_nom violates (x = its shortfall): each a
    reason for the filter to act."""
    count = 0
    for i in range(start, stop):
        count += d[i] - dot(C[i, :na], shortfall) > 0.0
    return count


@jit
def _least_violation(H, C, d, soft, scale):
    """(solved, y) of stages 4 and 6: min ½yᵀHy + ½w Σ scale_i σ_i² with the `soft` rows
    C y + σ >= d and the other rows held; the weights w of VIOLATION_WEIGHTS in turn. (No
    σ >= 0 rows: a negative σ only tightens its row and costs σ², so the optimum never has
    one.) Solved in σ' = √(w scale_i) σ, whose cost is ½|σ'|²: with w scale_i up to 1e8 in
    H itself, the dual method refused problems that Clarabel solves (an adversarial scene's
    stage 4, which then fell to stage 6 and a joint past its speed)."""
    nx = H.shape[0]
    index = np.flatnonzero(soft)
    rc = index.size
    held = np.flatnonzero(~soft)
    rows = rc + held.size
    C_s = np.zeros((rows, nx + rc))
    d_s = np.zeros(rows)
    for i in range(rc):
        C_s[i, :nx] = C[index[i]]
        d_s[i] = d[index[i]]
    for i in range(held.size):
        C_s[rc + i, :nx] = C[held[i]]
        d_s[rc + i] = d[held[i]]
    H_s = np.zeros((nx + rc, nx + rc))
    H_s[:nx, :nx] = H
    for i in range(rc):
        H_s[nx + i, nx + i] = 1.0
    for weight in VIOLATION_WEIGHTS:
        for i in range(rc):
            C_s[i, nx + i] = 1.0 / math.sqrt(weight * scale[index[i]])  # C y + σ >= d
        x, status, _ = solve_qp(H_s, C_s, d_s)
        if status == OPTIMAL:
            return True, x[:nx]
    return False, np.zeros(nx)


@jit
def safety_filter(state, model, qddot_nom, tau_nom, clearance_terms, clearances, path, margins,
                  acceleration_error, gravity_only, active, task_rows, gains, task_may_yield,
                  effort, speed_limits, use_speed_limits, hard_limits, position_lower,
                  position_upper, pfl, pair_radii):
    """(τ, the q̈ the plant has on the model at τ, stage, clearance rows, |J Δ| (the task's
    change, the path's own excluded), least h = d − d_s over the pairs, unreachable rows:
    violated clearance rows that no joint can change, limit rows that made the filter act,
    δs, power-and-force-limiting rows that made the filter act).

    state = [q; q̇]; model = [M (n²), C(q, q̇)q̇ (n), J (3n)] of the tool; clearance_terms
    = [d (p), ḋ (p), J_cᵀn̂ (p·n), ḧ − (J_cᵀn̂)·q̈ (p), d/dt(J_cᵀn̂)·q̇ (p), the speeds an
    error in the critical point can expose (p × 3, geometry/critical_points_kernels.py)] on
    the exact capsules; clearances = d_s of each pair (p); gains = [activation distance, k₀, k₁,
    yield weight, k_v, inertia floor, position k₀, position k₁, path weight, control
    period, joint speed target, contact speed target]. `hard_limits`: the joint speed and
    position rows (limits.py) outrank the clearance. `path` = [s, ṡ, s̈_nom, s_end, p′(s)
    (3), …] of a scaled path (control/path_scaling.py), or empty. `pfl` = (p, 4) rows [F, k, m_H, cap] of each
    pair's body region (contact_speed_rows), or (0, 4) without power and force limiting.
    `margins` (p): the part of each pair's clearance that is the tracker's error bound (0 for a
    scene known exactly), and `pair_radii` (p) the sum of the pair's two radii: the contact
    speed rows hold on any true geometry within that bound (contact_speed_rows).
    `acceleration_error` (n): the joints' measured q̈ − commanded q̈ (zeros for a model
    trusted), which the joint speed and position rows take where it pushes towards a limit
    (limits.py). See the module docstring.
    """
    n = state.size // 2
    q, qdot = state[:n], state[n:]
    M = model[:n * n].reshape(n, n)
    bias = model[n * n:n * n + n]
    J_full = model[n * n + n:].reshape(3, n)
    p = clearance_terms.size // (n + CLEARANCE_FIELDS)
    capsule_distance, distance_rate = clearance_terms[:p], clearance_terms[p:2 * p]
    JTu = clearance_terms[2 * p:2 * p + p * n].reshape(p, n)
    drift = clearance_terms[2 * p + p * n:3 * p + p * n]
    robot_drift = clearance_terms[3 * p + p * n:4 * p + p * n]
    across = clearance_terms[4 * p + p * n:].reshape(p, 3)
    activation, k0, k1, yield_weight, speed_gain, inertia_floor = (
        gains[0], gains[1], gains[2], gains[3], gains[4], gains[5])
    # The law compensates gravity only: the plant adds −M⁻¹Cq̇ to the commanded q̈.
    delta = -np.linalg.solve(M, bias) if gravity_only else np.zeros(n)
    # Drake's plant clips τ at the efforts: a saturated τ_nom, passed on, accelerates the arm
    # less. That decides whether to act; the rows keep τ within the efforts themselves.
    clipped = np.minimum(np.maximum(tau_nom, -effort), effort)
    saturation = np.zeros(n)
    if np.any(clipped != tau_nom):
        saturation = np.linalg.solve(M, clipped - tau_nom)
    J_task = np.empty((task_rows.size, active.size))
    for r in range(task_rows.size):
        for c in range(active.size):
            J_task[r, c] = J_full[task_rows[r], active[c]]
    na = active.size
    scaled = path.size > 0
    nx = na + 1 if scaled else na  # [Δ; δs]
    acc = qddot_nom + delta  # what the plant does at Δ = 0
    with_pfl = pfl.shape[0] > 0
    num_rows = (p * (2 if with_pfl else 1) + 2 * n + 2 * na + (2 * na if hard_limits else 0)
                + (2 if scaled else 0))
    C = np.zeros((num_rows, nx))
    d = np.zeros(num_rows)
    is_speed = np.zeros(num_rows, dtype=np.bool_)
    is_limit = np.zeros(num_rows, dtype=np.bool_)
    touching = np.zeros(num_rows, dtype=np.bool_)  # contact speed rows of pairs in contact
    no_contact = np.zeros(num_rows, dtype=np.bool_)  # ... of regions that permit none
    triggered = False
    count = unreachable = limit_triggers = pfl_triggers = 0  # rows: reasons to act
    # the least h = d − d_s of any pair (the activation distance without pairs)
    min_h = activation - (clearances.max() if p else 0.0)
    grip = np.empty(p)  # |J_cᵀn̂| of each pair
    for k in range(p):
        grip[k] = np.sqrt(dot(JTu[k], JTu[k]))
        min_h = min(min_h, capsule_distance[k] - clearances[k])
    reference = max(grip.max(), 1e-300) if p else 1.0
    r = 0
    for k in range(p):
        if capsule_distance[k] >= activation:
            continue
        h = capsule_distance[k] - clearances[k]
        need = -(dot(JTu[k], acc) + drift[k] + k1 * distance_rate[k] + k0 * h)
        passed_on = need - dot(JTu[k], saturation)  # what τ_nom, clipped, would leave
        if grip[k] <= GRIP_TOLERANCE * reference:
            unreachable += passed_on > 0.0  # no joint moves this distance: nothing to ask for
            continue
        for c in range(na):
            C[r, c] = JTu[k, active[c]]
        d[r] = need
        triggered = triggered or passed_on > 0.0
        count += 1
        r += 1
    shortfall = saturation[active]  # what the clipped τ_nom leaves of q̈_nom, on x
    first_contact = r
    if with_pfl:
        r = contact_speed_rows(C, d, r, M, acc, qdot, active, JTu, robot_drift,
                               capsule_distance, distance_rate, clearances, grip,
                               GRIP_TOLERANCE * reference, activation, speed_gain, pfl,
                               touching, no_contact, margins, pair_radii, across, gains[11])
        pfl_triggers = _violated_by_nominal(C, d, first_contact, r, na, shortfall)
        triggered = triggered or pfl_triggers > 0
    soft_rows = r  # the clearance and contact speed rows: stage 4 softens them
    for i in range(n):  # |τ_nom + M Δ| <= τ_max
        for c in range(na):
            C[r, c], C[r + 1, c] = M[i, active[c]], -M[i, active[c]]
        d[r], d[r + 1] = -effort[i] - tau_nom[i], tau_nom[i] - effort[i]
        r += 2
    first = r  # |q̇| <= v_max as first-order barriers
    target = gains[10] * speed_limits if hard_limits else speed_limits
    r = joint_speed_rows(C, d, r, acc, qdot, active, target, speed_gain,
                         acceleration_error)
    if hard_limits:
        end = joint_position_rows(C, d, r, acc, q, qdot, active, position_lower,
                                  position_upper, gains[6], gains[7], acceleration_error)
        # a joint's speed and position rows share their normals (∓e_j): one row each, the
        # tighter bound (fewer rows for the QP to scan, the same feasible set; stage 6 then
        # softens one row per joint and direction, and the log counts merged rows)
        for i in range(r - first):
            d[first + i] = max(d[first + i], d[r + i])
        C[r:end] = 0.0
        is_limit[first:r] = True
        limit_triggers = _violated_by_nominal(C, d, first, r, na, shortfall)
        triggered = triggered or limit_triggers > 0
    else:
        is_speed[first:r] = True
        if use_speed_limits:  # the URDF's limits are a reason to act; the bound is not
            for i in range(first, r):
                triggered = triggered or d[i] > 0.0
    if scaled:
        r = path_rows(C, d, r, na, path[0], path[1], path[2], gains[6], gains[7], count > 0,
                      gains[9])
    C, d, no_speed = C[:r], d[:r], ~is_speed[:r]
    if not triggered:
        return tau_nom, acc + saturation, INACTIVE, count, 0.0, min_h, unreachable, 0, 0.0, 0

    H_x = np.zeros((nx, nx))  # the metric: kinetic energy of the change (and δs's weight)
    for a in range(na):
        for b in range(na):
            H_x[a, b] = M[active[a], active[b]]
        H_x[a, a] += inertia_floor
    A = np.zeros((task_rows.size, nx))  # task consistency: A x = J Δ − p′(s) δs = 0
    A[:, :na] = J_task
    if scaled:
        H_x[na, na] = gains[8]
        for i in range(task_rows.size):
            A[i, na] = -path[4 + task_rows[i]]
    everything = np.ones(r, dtype=np.bool_)
    _, _, Vt = np.linalg.svd(A)
    Z = Vt[task_rows.size:].T.copy()  # null(A): A Z = 0
    H_null, C_null = mm(mm(Z.T, H_x), Z), mm(C, Z)  # the problem in null(A): x = Z y
    H = H_x  # the yield stages' metric, formed once stage 1 fails and the task may yield
    stage, x = PASSED_ON, np.zeros(nx)
    ok, y = _attempt(H_null, C_null, d, everything)
    if ok:
        stage, x = NULL_SPACE, mv(Z, y)
    elif task_may_yield:
        H = H_x + yield_weight * mm(A.T, A)
        ok, y = _attempt(H, C, d, everything)
        if ok:
            stage, x = TASK_YIELDS, y
        elif not hard_limits:
            ok, y = _attempt(H, C, d, no_speed)
            if ok:
                stage, x = WITHOUT_SPEED_ROWS, y
    elif not hard_limits:
        ok, y = _attempt(H_null, C_null, d, no_speed)
        if ok:
            stage, x = WITHOUT_SPEED_ROWS, mv(Z, y)
    if stage == PASSED_ON:  # the least violation; in the null space unless the task may yield
        soft = touching[:r].copy()  # the clearance rows and the contact speed rows of parts
        soft[:first_contact] = True  # in contact; the others held
        scale = np.ones(r)
        scale[first_contact:soft_rows] = CONTACT_WEIGHT_FACTOR
        ok, x = _least_violation_in(H, H_null, C, C_null, Z, d, soft, scale, task_may_yield)
        for widen in range(2):  # the rows of parts that permit contact, then all of them
            if ok:
                break
            added = False
            for i in range(first_contact, soft_rows):
                if not soft[i] and (widen == 1 or not no_contact[i]):
                    soft[i] = added = True
            if added:
                ok, x = _least_violation_in(H, H_null, C, C_null, Z, d, soft, scale,
                                            task_may_yield)
        if ok:
            stage = LEAST_VIOLATION
        elif hard_limits:  # the limits at odds with the efforts: soften them too, above all
            soft |= is_limit[:r]
            scale[is_limit[:r]] = LIMIT_WEIGHT_FACTOR
            ok, x = _least_violation_in(H, H_null, C, C_null, Z, d, soft, scale,
                                        task_may_yield)
            if ok:
                stage = LIMITS_SOFTENED
        if not ok:  # τ_nom (the plant clips it at the efforts) and its own path, δs = 0
            return tau_nom, acc + saturation, PASSED_ON, count, 0.0, min_h, unreachable, \
                limit_triggers, 0.0, pfl_triggers
    step = np.zeros(n)
    for c in range(na):
        step[active[c]] = x[c]
    task_change = mv(A, x)
    return (tau_nom + mv(M, step), acc + step, stage, count,
            np.sqrt(dot(task_change, task_change)), min_h, unreachable, limit_triggers,
            x[na] if scaled else 0.0, pfl_triggers)


@jit
def _least_violation_in(H, H_null, C, C_null, Z, d, soft, scale, task_may_yield):
    """_least_violation over the whole change if the task may yield, else in null(A)."""
    if task_may_yield:
        return _least_violation(H, C, d, soft, scale)
    ok, y = _least_violation(H_null, C_null, d, soft, scale)
    return ok, mv(Z, y)
