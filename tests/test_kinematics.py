"""Screw-axis Jacobians against Drake, and their rates against finite differences."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from lwa4_drake.robot import BODY_NAMES
from tests.conftest import random_configuration


def screws_at(arm, q):
    _, plant_context, _ = arm.contexts(q)
    poses = arm.chain.body_poses(plant_context)
    return arm.chain.screws(poses), poses, plant_context


def test_jacobians_match_drake(arm, rng):
    plant = arm.plant
    for _ in range(30):
        q = random_configuration(rng, arm)
        screws, poses, plant_context = screws_at(arm, q)
        for k in range(1, 8):
            p_B = rng.normal(size=3) * 0.2
            p_W = poses[k - 1].multiply(p_B)
            J = screws.jacobians(p_W[None], np.array([k]))[0]
            frame = plant.GetBodyByName(BODY_NAMES[k - 1], arm.model).body_frame()
            J_drake = plant.CalcJacobianTranslationalVelocity(
                plant_context, JacobianWrtVariable.kV, frame, p_B, plant.world_frame(),
                plant.world_frame())
            np.testing.assert_allclose(J, J_drake, atol=1e-12)


def test_jacobian_rate_matches_central_difference_and_drake_bias(arm, rng):
    plant = arm.plant
    h = 1e-6
    for _ in range(20):
        q = random_configuration(rng, arm)
        qdot = rng.normal(size=7)
        k = int(rng.integers(1, 8))
        p_B = rng.normal(size=3) * 0.2

        def jacobian(qq):
            screws, poses, _ = screws_at(arm, qq)
            return screws.jacobians(poses[k - 1].multiply(p_B)[None], np.array([k]))[0]

        screws, poses, plant_context = screws_at(arm, q)
        p_W = poses[k - 1].multiply(p_B)
        J_dot = screws.jacobian_derivatives(p_W[None], np.array([k]), qdot)[0]
        reference = (jacobian(q + h * qdot) - jacobian(q - h * qdot)) / (2 * h)
        np.testing.assert_allclose(J_dot, reference, atol=1e-7)

        plant.SetVelocities(plant_context, qdot)
        frame = plant.GetBodyByName(BODY_NAMES[k - 1], arm.model).body_frame()
        bias = plant.CalcBiasTranslationalAcceleration(
            plant_context, JacobianWrtVariable.kV, frame, p_B, plant.world_frame(),
            plant.world_frame()).ravel()
        np.testing.assert_allclose(J_dot @ qdot, bias, atol=1e-10)
