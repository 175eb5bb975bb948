"""A straightforward reference implementation of eqs. (11)-(18), for checking the fast one.

Everything per point and per pair in plain loops: Drake's own point Jacobians,
J̇ from Drake's body spatial velocities (not from the chain's screw rates),
numpy's SVD pseudo-inverse, and the escape velocity summed pair by pair.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from lwa4_drake.robot.lwa4 import BODY_NAMES, JOINT_NAMES


def point_jacobian_and_rate(plant, context, model, k: int, p_W: np.ndarray):
    """J (3×n) and J̇ (3×n) of the world point p_W fixed in arm_k_link."""
    W = plant.world_frame()
    body = plant.GetBodyByName(BODY_NAMES[k - 1], model)
    p_B = plant.EvalBodyPoseInWorld(context, body).inverse().multiply(p_W)
    J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, body.body_frame(),
                                                p_B, W, W)
    qdot = plant.GetVelocities(context)
    p_dot = J @ qdot
    J_dot = np.zeros_like(J)
    for j in range(k):
        joint = plant.GetJointByName(JOINT_NAMES[j], model)
        X_WJ = joint.frame_on_child().CalcPoseInWorld(context)
        z, o = X_WJ.rotation().matrix() @ joint.revolute_axis(), X_WJ.translation()
        if j == 0:
            omega, o_dot = np.zeros(3), np.zeros(3)
        else:
            parent = joint.parent_body()
            V = plant.EvalBodySpatialVelocityInWorld(context, parent)
            X_WP = plant.EvalBodyPoseInWorld(context, parent)
            omega = V.rotational()
            o_dot = V.translational() + np.cross(omega, o - X_WP.translation())
        J_dot[:, j] = np.cross(np.cross(omega, z), p_W - o) + np.cross(z, p_dot - o_dot)
    return J, J_dot


def reference_critical_points(query_object, table, line_model: bool):
    """Per pair (d, c, û, a, e, sliding, |c − o|, o, k) from Drake's poses and witness points,
    pair by pair."""
    found = {}
    for pair in query_object.ComputeSignedDistancePairwiseClosestPoints(np.inf):
        entry = table.lookup.get((pair.id_A.get_value(), pair.id_B.get_value()))
        if entry is not None:
            k, robot_is_A = entry
            found[k] = (pair.distance, (pair.p_ACa if robot_is_A else pair.p_BCb)[2])
    points = []
    for k in range(table.num_pairs):
        link, obstacle = table.links[table.link_of_pair[k]], table.obstacles[table.obstacle_of_pair[k]]
        X = query_object.GetPoseInWorld(link.geometry_id)
        e = X.rotation().matrix()[:, 2] * link.length
        a = X.translation() - 0.5 * e
        o = obstacle.centre
        d, witness_z = found[k]
        if line_model:
            s, sliding = np.dot(o - a, e) / link.length**2, True
        else:
            s = min(max(witness_z / link.length + 0.5, 0.0), 1.0)
            sliding = 0.0 < s < 1.0
        c = a + s * e
        centre_distance = np.linalg.norm(c - o)
        if line_model:
            d = centre_distance - link.radius - obstacle.radius
        points.append((d, c, (c - o) / centre_distance, a, e, sliding, centre_distance, o,
                       link.joint_count))
    return points


def reference_objective(plant, context, model, query_object, table, line_model, weight, gain):
    """g and ġ of eq. (17), pair by pair (critical points from the same SceneGraph query)."""
    n = plant.num_velocities()
    qdot = plant.GetVelocities(context)
    g, g_dot = np.zeros(n), np.zeros(n)
    for d, c, u, a, e, sliding, centre_distance, o, link in reference_critical_points(
            query_object, table, line_model):
        J_c, J_c_dot = point_jacobian_and_rate(plant, context, model, link, c)
        J_a, _ = point_jacobian_and_rate(plant, context, model, link, a)
        J_b, _ = point_jacobian_and_rate(plant, context, model, link, a + e)
        phi, dphi = (float(x[0]) for x in weight(np.array([d]), gain))
        c_rate = J_c @ qdot
        e_rate = (J_b - J_a) @ qdot
        s_rate = 0.0
        if sliding:
            s_rate = (np.dot(o - a, e_rate) - np.dot(J_a @ qdot, e)) / np.dot(e, e)
        w_rate = c_rate + s_rate * e
        u_rate = (w_rate - u * np.dot(u, w_rate)) / max(centre_distance, 1e-6)
        g += phi * J_c.T @ u
        g_dot += (dphi * np.dot(u, c_rate) * J_c.T @ u + phi * (
            J_c_dot.T @ u + s_rate * (J_b - J_a).T @ u + J_c.T @ u_rate))
    return g, g_dot


def reference_torque(plant, context, model, tool_frame, x_d, xdot_d, xddot_d, g, g_dot,
                     settings, strict: bool):
    """τ of eq. (11) with θ̈_N of (13) (all joints active, all task rows, no damping)."""
    W = plant.world_frame()
    qdot = plant.GetVelocities(context)
    tip = plant.CalcPointsPositions(context, tool_frame, np.zeros(3), W).ravel()
    J, J_dot = point_jacobian_and_rate(plant, context, model, 7, tip)
    J_pinv = np.linalg.pinv(J)
    A_inv = np.linalg.inv(J @ J.T)
    J_pinv_dot = J_dot.T @ A_inv - J_pinv @ (J_dot @ J.T + J @ J_dot.T) @ A_inv
    P = np.eye(7) - J_pinv @ J
    P_dot = -(J_pinv_dot @ J + J_pinv @ J_dot)
    e, e_dot = x_d - tip, xdot_d - J @ qdot
    theta = P @ g_dot + P_dot @ g + settings.kn * (P @ (g - qdot))
    if strict:
        theta = theta + J_pinv @ J_dot @ P @ g
    qddot = J_pinv @ (xddot_d + settings.kv * e_dot + settings.kp * e - J_dot @ qdot) + theta
    N = plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context)
    return plant.CalcMassMatrix(context) @ qddot + N
