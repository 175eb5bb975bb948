"""Right pseudo-inverse J⁺ = Jᵀ(JJᵀ)⁻¹ (eq. 8), its rate J̇⁺, and the null-space projector.

Near a singularity the inverse is damped (Nakamura & Hanafusa's damped least
squares): J⁺ = Jᵀ(JJᵀ + μ²I)⁻¹ with μ² = μ_max² (1 − (σ_min/σ_0)²) when the
smallest singular value σ_min of J falls below the threshold σ_0, and μ = 0
otherwise. The rate treats μ as constant:

    J̇⁺ = J̇ᵀA⁻¹ − J⁺(J̇Jᵀ + JJ̇ᵀ)A⁻¹,   A = JJᵀ + μ²I,

exact for μ = 0 (SPEC §3). With damping on, the identities (19)-(25) hold only
approximately; the controller reports when that happens.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Damping:
    """σ_0 (m/rad): damping starts below it; μ_max (m/rad): damping at σ_min = 0."""

    threshold: float = 0.02
    max_damping: float = 0.02


@dataclass(frozen=True)
class PseudoInverse:
    J_pinv: np.ndarray  # (n, m)
    A_inv: np.ndarray  # (m, m) = (JJᵀ + μ²I)⁻¹
    sigma_min: float
    damping: float  # μ² actually used

    @property
    def damped(self) -> bool:
        return self.damping > 0.0


def pseudo_inverse(J: np.ndarray, damping: Damping) -> PseudoInverse:
    A = J @ J.T
    sigma_min = float(np.sqrt(max(np.linalg.eigvalsh(A)[0], 0.0)))
    mu_sq = 0.0
    if sigma_min < damping.threshold:
        mu_sq = damping.max_damping**2 * (1.0 - (sigma_min / damping.threshold) ** 2)
        A = A + mu_sq * np.eye(A.shape[0])
    A_inv = np.linalg.inv(A)
    return PseudoInverse(J.T @ A_inv, A_inv, sigma_min, mu_sq)


def pseudo_inverse_rate(J: np.ndarray, J_dot: np.ndarray, pinv: PseudoInverse) -> np.ndarray:
    """J̇⁺ (n, m)."""
    return J_dot.T @ pinv.A_inv - pinv.J_pinv @ (J_dot @ J.T + J @ J_dot.T) @ pinv.A_inv


def null_space_projector(J: np.ndarray, J_pinv: np.ndarray) -> np.ndarray:
    """P = I − J⁺J (eqs. 23-25)."""
    return np.eye(J.shape[1]) - J_pinv @ J
