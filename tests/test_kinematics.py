"""Screw-axis Jacobians against Drake, and their rates against finite differences."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from lwa4_drake.kinematics import moving_mask
from lwa4_drake.robot import BODY_NAMES
from tests.conftest import random_configuration


def point_jacobian(arm, q, k, p_B, qdot=None):
    """(J, J̇ or None, p_W, plant_context) of point p_B fixed in arm_k_link."""
    _, plant_context, _ = arm.contexts(q)
    body = arm.plant.GetBodyByName(BODY_NAMES[k - 1], arm.model)
    p_W = arm.plant.EvalBodyPoseInWorld(plant_context, body).multiply(p_B)
    screws, _, _ = arm.chain.tool_kinematics(plant_context)
    mask = moving_mask(np.array([k]), 7)
    if qdot is None:
        return screws.jacobians(p_W[None], mask)[0], None, p_W, plant_context
    J, J_dot = screws.jacobians_and_rates(p_W[None], mask, qdot)
    return J[0], J_dot[0], p_W, plant_context


def drake_frame(arm, k):
    return arm.plant.GetBodyByName(BODY_NAMES[k - 1], arm.model).body_frame()


def test_jacobians_match_drake(arm, rng):
    plant = arm.plant
    for _ in range(30):
        q = random_configuration(rng, arm)
        for k in range(1, 8):
            p_B = rng.normal(size=3) * 0.2
            J, _, _, plant_context = point_jacobian(arm, q, k, p_B)
            J_drake = plant.CalcJacobianTranslationalVelocity(
                plant_context, JacobianWrtVariable.kV, drake_frame(arm, k), p_B,
                plant.world_frame(), plant.world_frame())
            np.testing.assert_allclose(J, J_drake, atol=1e-12)
            J_both, _, _, _ = point_jacobian(arm, q, k, p_B, np.ones(7))
            np.testing.assert_array_equal(J_both, J)


def test_jacobian_rate_matches_central_difference_and_drake_bias(arm, rng):
    plant = arm.plant
    h = 1e-6
    for _ in range(20):
        q = random_configuration(rng, arm)
        qdot = rng.normal(size=7)
        k = int(rng.integers(1, 8))
        p_B = rng.normal(size=3) * 0.2
        _, J_dot, _, plant_context = point_jacobian(arm, q, k, p_B, qdot)
        reference = (point_jacobian(arm, q + h * qdot, k, p_B)[0]
                     - point_jacobian(arm, q - h * qdot, k, p_B)[0]) / (2 * h)
        np.testing.assert_allclose(J_dot, reference, atol=1e-7)

        plant.SetVelocities(plant_context, qdot)
        bias = plant.CalcBiasTranslationalAcceleration(
            plant_context, JacobianWrtVariable.kV, drake_frame(arm, k), p_B, plant.world_frame(),
            plant.world_frame()).ravel()
        np.testing.assert_allclose(J_dot @ qdot, bias, atol=1e-10)


def test_tool_kinematics_gives_the_tool_point_and_its_jacobian(arm, rng):
    from lwa4_drake.dh import tool_position

    for _ in range(10):
        q = random_configuration(rng, arm)
        _, plant_context, _ = arm.contexts(q)
        screws, tip, J = arm.chain.tool_kinematics(plant_context)
        np.testing.assert_allclose(tip, tool_position(q), atol=1e-9)
        np.testing.assert_allclose(screws.jacobians(tip[None], moving_mask([7], 7))[0], J,
                                   atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(screws.axes, axis=1), 1.0)
