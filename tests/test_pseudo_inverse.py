"""Pseudo-inverse and projector identities (19)-(25), J̇⁺, and damping near singularities."""

from __future__ import annotations

import numpy as np

from lwa4_drake.common.linalg import inverse, spd_solve, symmetric_min_eigenvalue
from lwa4_drake.control.law.damping import Damping
from lwa4_drake.control.law.kernels import pseudo_inverse, pseudo_inverse_rate
from tests.conftest import random_configuration

UNDAMPED = (1e-12, 0.0)


def tip_jacobian(arm, q, qdot=None):
    kinematics = arm.chain(q, np.zeros(7) if qdot is None else qdot)
    return kinematics.J if qdot is None else (kinematics.J, kinematics.J_dot)


def test_identities_19_to_25(arm, rng):
    for _ in range(50):
        J = tip_jacobian(arm, random_configuration(rng, arm))
        Jp = pseudo_inverse(J, *UNDAMPED)[0]
        P = np.eye(7) - Jp @ J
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
        J_pinv, A_inv, _, _ = pseudo_inverse(J, *UNDAMPED)
        rate = pseudo_inverse_rate(J, J_dot, J_pinv, A_inv)

        def pinv(qq):
            return pseudo_inverse(tip_jacobian(arm, qq), *UNDAMPED)[0]

        reference = (pinv(q + h * qdot) - pinv(q - h * qdot)) / (2 * h)
        np.testing.assert_allclose(rate, reference, atol=1e-5 * max(1, np.abs(reference).max()))


def test_damping_takes_over_at_the_stretched_singularity(arm):
    J = tip_jacobian(arm, np.zeros(7))  # arm straight up: the tip cannot move along z
    d = Damping()
    J_pinv, _, sigma_min, mu_sq = pseudo_inverse(J, d.threshold, d.max_damping)
    assert sigma_min < 1e-9
    assert mu_sq > 0
    assert np.isfinite(J_pinv).all()
    assert np.abs(J_pinv).max() < 1.0 / d.max_damping
    healthy = pseudo_inverse(tip_jacobian(arm, np.radians([0, -25, 0, -35, 0, -10, 0])),
                             d.threshold, d.max_damping)
    assert healthy[3] == 0.0


def test_closed_form_eigenvalue_and_inverse_match_lapack(rng):
    for m in (1, 2, 3):
        for _ in range(200):
            B = rng.normal(size=(m, 7)) * rng.uniform(0.01, 1.0)
            A = B @ B.T
            assert abs(symmetric_min_eigenvalue(A) - np.linalg.eigvalsh(A)[0]) < 1e-13 * np.abs(
                A).max()
            np.testing.assert_allclose(inverse(A), np.linalg.inv(A), rtol=1e-9, atol=1e-12)


def test_cholesky_solve_of_a_leading_block_matches_lapack(rng):
    for m in range(1, 9):
        B = rng.normal(size=(m, m + 2))
        A = np.zeros((10, 10))  # the QP keeps NᵀH⁻¹N in the leading block of a larger array
        A[:m, :m] = B @ B.T + 1e-3 * np.eye(m)
        b = rng.normal(size=m)
        np.testing.assert_allclose(spd_solve(A, b), np.linalg.solve(A[:m, :m], b), rtol=1e-8)
    indefinite = np.zeros((3, 3))  # not positive definite: LAPACK's LU
    indefinite[:2, :2] = [[1.0, 2.0], [2.0, 1.0]]
    np.testing.assert_allclose(spd_solve(indefinite, np.array([3.0, 3.0])), [1.0, 1.0])
