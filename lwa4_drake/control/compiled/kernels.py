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
from lwa4_drake.control.law.kernels import law_tick, saturated_objective
from lwa4_drake.control.objective.kernels import objective_from
from lwa4_drake.control.safety.kernels import safety_filter
from lwa4_drake.geometry.critical_points_kernels import critical_points
from lwa4_drake.robot.dynamics_kernels import chain_dynamics
from lwa4_drake.robot.kinematics_kernels import chain_kinematics


@jit
def exact_distances(q, qdot, motion, objective):
    """The capsule model's signed distance of every pair, in closed form; NaN for all when no
    pair's distance is Drake's in the blocks (`objective`: objective_constants)."""
    (base_rotation, base_translation, joint_rotations, joint_translations, tool_point, body,
     start, extent, link_radius, obstacle, obstacle_radius, from_drake, line_model, _, _, _,
     _, _) = objective
    distance = np.full(body.size, np.nan)
    if not (line_model or from_drake.any()):
        return distance
    origins, screws, rates, twists, _, _, _ = chain_kinematics(
        q, qdot, base_rotation, base_translation, joint_rotations, joint_translations,
        tool_point)
    return critical_points(distance, body, start, extent, link_radius, obstacle,
                           obstacle_radius, motion, np.zeros_like(from_drake), False, origins,
                           screws, rates, twists)[0]


@jit
def nominal_tick(state, motion, obstacle_motion, gain, disturbance, pull, dynamics, full,
                 objective, speed_limits, law):
    """(τ, q̈, controller_log, the objective vector the law took (the plan's pull and the bound on
    g applied), the clearance vector, M, C(q, q̇)q̇, J,
    status) of the objective and the law: the blocks' NullSpaceObjective and
    TaskSpaceController at `state` = [q; q̇], the chain's kinematics computed once. `motion` = [x_d, ẋ_d, ẍ_d]; `obstacle_motion`
    (m, 18) the obstacles' rows; `disturbance` τ̂ (zeros: none); `dynamics` chain_dynamics's
    constants; `full`: N = C(q, q̇)q̇ − τ_g, else −τ_g; `pull` a posture plan's [g, ġ] in
    place of the objective's (control/objective/guide.py; empty: none); `objective`
    objective_constants;
    `speed_limits` the bound on g (empty: none); `law` law_constants."""
    n = state.size // 2
    q, qdot = state[:n], state[n:]
    M, bias, gravity = chain_dynamics(q, qdot, *dynamics)
    N = (bias - gravity if full else -gravity) - disturbance
    origins, screws, rates, twists, tip, J, J_dot = chain_kinematics(q, qdot, *objective[:5])
    vector, clearance = objective_from(
        qdot, origins, screws, rates, twists, exact_distances(q, qdot, obstacle_motion, objective),
        obstacle_motion, gain, *objective[5:])
    if pull.size:
        vector[:2 * n] = pull
    if speed_limits.size:
        vector = saturated_objective(vector, speed_limits)
    torque, qddot, log, _, status = law_tick(q, qdot, M, N, motion, vector, tip, J, J_dot,
                                             law[0], *law[6:])
    return torque, qddot, log, vector, clearance, M, bias, J, status


@jit
def filtered_tick(state, motion, obstacle_motion, gain, disturbance, pull, dynamics, full,
                  objective, speed_limits, law, clearances, path, margin, acceleration_error,
                  safety):
    """nominal_tick's tick through the safety filter: (its nine results, safety_filter's
    result). `clearances` d_s per pair, `margin` the tracker's per pair (zeros: none), `path`
    the path_state (empty: none), `acceleration_error` ε̂ (zeros: none), `safety`
    safety_filter's constants (control/safety/system.py filter_constants)."""
    nominal = nominal_tick(state, motion, obstacle_motion, gain, disturbance, pull, dynamics,
                           full, objective, speed_limits, law)
    torque, qddot, _, _, clearance, M, bias, J, _ = nominal
    model = np.concatenate((M.ravel(), bias, J.ravel()))
    return nominal, safety_filter(state, model, qddot, torque, clearance, clearances + margin,
                                  path, margin, acceleration_error, *safety)
