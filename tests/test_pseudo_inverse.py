"""Pseudo-inverse and projector identities (19)-(25), J̇⁺, and damping near singularities."""

from __future__ import annotations

import numpy as np

from lwa4_drake.pseudo_inverse import (
    Damping,
    null_space_projector,
    pseudo_inverse,
    pseudo_inverse_rate,
)
from tests.conftest import random_configuration
from tests.test_kinematics import point_jacobian

UNDAMPED = Damping(threshold=1e-12, max_damping=0.0)


def tip_jacobian(arm, q, qdot=None):
    J, J_dot, _, _ = point_jacobian(arm, q, 7, arm.tool_point, qdot)
    return J if qdot is None else (J, J_dot)


def test_identities_19_to_25(arm, rng):
    for _ in range(50):
        J = tip_jacobian(arm, random_configuration(rng, arm))
        Jp = pseudo_inverse(J, UNDAMPED).J_pinv
        P = null_space_projector(J, Jp)
        np.testing.assert_allclose(J @ Jp, np.eye(3), atol=1e-9)
        np.testing.assert_allclose(J @ Jp @ J, J, atol=1e-9)  # (19)
        np.testing.assert_allclose(Jp @ J @ Jp, Jp, atol=1e-8)  # (20)
        np.testing.assert_allclose((Jp @ J).T, Jp @ J, atol=1e-9)  # (21)
        np.testing.assert_allclose((J @ Jp).T, J @ Jp, atol=1e-9)  # (22)
        np.testing.assert_allclose(P.T, P, atol=1e-9)  # (23)
        np.testing.assert_allclose(P @ P, P, atol=1e-9)  # (24)
        np.testing.assert_allclose(P @ Jp, 0, atol=1e-8)  # (25)
        np.testing.assert_allclose(J @ P, 0, atol=1e-9)  # (29)
        np.testing.assert_allclose(Jp, np.linalg.pinv(J), atol=1e-8)


def test_pseudo_inverse_rate_matches_central_difference(arm, rng):
    h = 1e-6
    for _ in range(20):
        q, qdot = random_configuration(rng, arm), rng.normal(size=7)
        J, J_dot = tip_jacobian(arm, q, qdot)
        rate = pseudo_inverse_rate(J, J_dot, pseudo_inverse(J, UNDAMPED))

        def pinv(qq):
            return pseudo_inverse(tip_jacobian(arm, qq), UNDAMPED).J_pinv

        reference = (pinv(q + h * qdot) - pinv(q - h * qdot)) / (2 * h)
        np.testing.assert_allclose(rate, reference, atol=1e-5 * max(1, np.abs(reference).max()))


def test_damping_takes_over_at_the_stretched_singularity(arm):
    J = tip_jacobian(arm, np.zeros(7))  # arm straight up: the tip cannot move along z
    result = pseudo_inverse(J, Damping())
    assert result.sigma_min < 1e-9
    assert result.damped and result.damping > 0
    assert np.isfinite(result.J_pinv).all()
    assert np.abs(result.J_pinv).max() < 1.0 / Damping().max_damping
    healthy = pseudo_inverse(tip_jacobian(arm, np.radians([0, -25, 0, -35, 0, -10, 0])), Damping())
    assert not healthy.damped
