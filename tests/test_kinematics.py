"""The compiled chain kinematics against Drake, and its rates against finite differences."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from lwa4_drake.robot.lwa4 import BODY_NAMES
from tests.conftest import random_configuration


def point_jacobian(kinematics, k: int, p_W: np.ndarray) -> np.ndarray:
    """J (3×n) of a world point fixed on arm_k_link, from the screws: m_j − p × z_j (eq. 4)."""
    z, m = kinematics.screws[:, :3], kinematics.screws[:, 3:]
    J = (m - np.cross(p_W, z)).T
    J[:, k:] = 0.0
    return J


def drake_frame(arm, k):
    return arm.plant.GetBodyByName(BODY_NAMES[k - 1], arm.model).body_frame()


def test_body_origins_and_axes_match_drake(arm, rng):
    for _ in range(20):
        q = random_configuration(rng, arm)
        _, plant_context, _ = arm.contexts(q)
        kinematics = arm.chain(q, np.zeros(7))
        for k in range(1, 8):
            X = drake_frame(arm, k).CalcPoseInWorld(plant_context)
            np.testing.assert_allclose(kinematics.origins[k - 1], X.translation(), atol=1e-12)
            np.testing.assert_allclose(kinematics.screws[k - 1, :3], X.rotation().matrix()[:, 2],
                                       atol=1e-12)


def test_jacobians_match_drake(arm, rng):
    plant = arm.plant
    for _ in range(30):
        q = random_configuration(rng, arm)
        _, plant_context, _ = arm.contexts(q)
        kinematics = arm.chain(q, rng.normal(size=7))
        for k in range(1, 8):
            p_B = rng.normal(size=3) * 0.2
            p_W = plant.EvalBodyPoseInWorld(
                plant_context, plant.GetBodyByName(BODY_NAMES[k - 1], arm.model)).multiply(p_B)
            J_drake = plant.CalcJacobianTranslationalVelocity(
                plant_context, JacobianWrtVariable.kV, drake_frame(arm, k), p_B,
                plant.world_frame(), plant.world_frame())
            np.testing.assert_allclose(point_jacobian(kinematics, k, p_W), J_drake, atol=1e-12)


def test_tool_jacobian_rate_matches_central_difference_and_drake_bias(arm, rng):
    plant = arm.plant
    h = 1e-6
    tool = plant.GetFrameByName("lwa4_tool")
    for _ in range(20):
        q, qdot = random_configuration(rng, arm), rng.normal(size=7)
        kinematics = arm.chain(q, qdot)
        reference = (arm.chain(q + h * qdot, qdot).J - arm.chain(q - h * qdot, qdot).J) / (2 * h)
        np.testing.assert_allclose(kinematics.J_dot, reference, atol=1e-7)
        _, plant_context, _ = arm.contexts(q, qdot)
        bias = plant.CalcBiasTranslationalAcceleration(
            plant_context, JacobianWrtVariable.kV, tool, np.zeros(3), plant.world_frame(),
            plant.world_frame()).ravel()
        np.testing.assert_allclose(kinematics.J_dot @ qdot, bias, atol=1e-10)


def test_screw_rates_and_twists_match_finite_differences_and_drake(arm, rng):
    plant = arm.plant
    h = 1e-6
    for _ in range(10):
        q, qdot = random_configuration(rng, arm), rng.normal(size=7)
        kinematics = arm.chain(q, qdot)
        reference = (arm.chain(q + h * qdot, qdot).screws
                     - arm.chain(q - h * qdot, qdot).screws) / (2 * h)
        np.testing.assert_allclose(kinematics.screw_rates, reference, atol=1e-7)
        _, plant_context, _ = arm.contexts(q, qdot)
        for k in range(1, 8):
            body = plant.GetBodyByName(BODY_NAMES[k - 1], arm.model)
            V = plant.EvalBodySpatialVelocityInWorld(plant_context, body)
            origin = kinematics.origins[k - 1]
            omega, v0 = kinematics.twists[k - 1, :3], kinematics.twists[k - 1, 3:]
            np.testing.assert_allclose(omega, V.rotational(), atol=1e-10)
            np.testing.assert_allclose(np.cross(omega, origin) + v0, V.translational(),
                                       atol=1e-10)


def test_tool_point_and_jacobian(arm, rng):
    from lwa4_drake.robot.dh import tool_position

    plant = arm.plant
    tool = plant.GetFrameByName("lwa4_tool")
    for _ in range(10):
        q = random_configuration(rng, arm)
        _, plant_context, _ = arm.contexts(q)
        kinematics = arm.chain(q, np.zeros(7))
        np.testing.assert_allclose(kinematics.tip, tool_position(q), atol=1e-9)
        J_drake = plant.CalcJacobianTranslationalVelocity(
            plant_context, JacobianWrtVariable.kV, tool, np.zeros(3), plant.world_frame(),
            plant.world_frame())
        np.testing.assert_allclose(kinematics.J, J_drake, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(kinematics.screws[:, :3], axis=1), 1.0)
