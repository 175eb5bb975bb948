"""The controller's tick in one compiled call: from the measured state to the torque.

The arm's M, C(q, q̇)q̇ and τ_g (robot/dynamics_kernels.py), the critical points
(geometry/critical_points_kernels.py), the objective (16)-(18), the law (11)-(13) and, with the
safety filter, its rows and QP (control/safety/kernels.py): the kernels the blocks call, in the
blocks' order, so the two runtimes agree to rounding. One thing differs: a static sphere's
distance, which the objective block asks of Drake's SceneGraph query, is its closed form here
(|c − o| − r_link − r_obstacle at the segments' closest points; tests hold the two together).
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.common.jit import jit
from lwa4_drake.control.law.kernels import law_tick, model_vector, saturated_objective
from lwa4_drake.control.objective.kernels import objective_from
from lwa4_drake.control.safety.kernels import safety_filter
from lwa4_drake.robot.dynamics_kernels import chain_dynamics
from lwa4_drake.robot.kinematics_kernels import CHAIN_CONSTANTS, chain_kinematics

#: law_constants's entries: q_hold, the chain's constants, then the law's own.
LAW_OWN = 1 + CHAIN_CONSTANTS


@jit
def nominal_terms(state, motion, obstacle_motion, gain, disturbance, pull, dynamics, full,
                  objective, speed_limits, law):
    """(τ, q̈, controller_log, the objective vector (the objective block's), the clearance
    vector, M, C(q, q̇)q̇, J, status) of the objective and the law: the blocks'
    NullSpaceObjective and TaskSpaceController at `state` = [q; q̇], the chain's kinematics
    computed once. `motion` = [x_d, ẋ_d, ẍ_d]; `obstacle_motion` (m, 18) the obstacles' rows;
    `disturbance` τ̂ (zeros: none); `pull` a posture plan's [g, ġ] in place of the
    objective's (control/objective/guide.py; empty: none); `dynamics` chain_dynamics's
    constants; `full`: N = C(q, q̇)q̇ − τ_g, else −τ_g; `objective` objective_constants with no
    pair's distance Drake's (the kernel computes them all); `speed_limits` the bound on g
    (empty: none); `law` law_constants."""
    n = state.size // 2
    q, qdot = state[:n], state[n:]
    M, bias, gravity = chain_dynamics(q, qdot, *dynamics)
    N = (bias - gravity if full else -gravity) - disturbance
    origins, screws, rates, twists, tip, J, J_dot = chain_kinematics(
        q, qdot, *objective[:CHAIN_CONSTANTS])
    no_drake = np.full(objective[CHAIN_CONSTANTS].size, np.nan)  # (every distance computed)
    vector, clearance = objective_from(qdot, origins, screws, rates, twists, no_drake,
                                       obstacle_motion, gain, *objective[CHAIN_CONSTANTS:])
    used = vector
    if pull.size:
        used = vector.copy()
        used[:2 * n] = pull
    if speed_limits.size:
        used = saturated_objective(used, speed_limits)
    torque, qddot, log, _, status = law_tick(q, qdot, M, N, motion, used, tip, J, J_dot,
                                             law[0], *law[LAW_OWN:])
    return torque, qddot, log, vector, clearance, M, bias, J, status


@jit
def nominal_tick(state, motion, obstacle_motion, gain, disturbance, pull, dynamics, full,
                 objective, speed_limits, law):
    """(τ, q̈, controller_log, the objective vector, status): what the block outputs of
    nominal_terms (each array returned to Python is boxed, at some 0.4 µs)."""
    torque, qddot, log, vector, _, _, _, _, status = nominal_terms(
        state, motion, obstacle_motion, gain, disturbance, pull, dynamics, full, objective,
        speed_limits, law)
    return torque, qddot, log, vector, status


@jit
def filtered_tick(state, motion, obstacle_motion, gain, disturbance, pull, dynamics, full,
                  objective, speed_limits, law, clearances, path, margin, acceleration_error,
                  safety):
    """nominal_terms's tick through the safety filter: (controller_log, the objective
    vector, status, safety_filter's result). `clearances` d_s per pair, `margin` the
    tracker's per pair (zeros: none), `path` the path_state (empty: none),
    `acceleration_error` ε̂ (zeros: none), `safety` safety_filter's constants
    (control/safety/system.py filter_constants)."""
    torque, qddot, log, vector, clearance, M, bias, J, status = nominal_terms(
        state, motion, obstacle_motion, gain, disturbance, pull, dynamics, full, objective,
        speed_limits, law)
    return log, vector, status, safety_filter(
        state, model_vector(M, bias, J), qddot, torque, clearance, clearances + margin, path,
        margin, acceleration_error, *safety)
