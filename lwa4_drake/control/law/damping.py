"""Damping of the right pseudo-inverse J⁺ = Jᵀ(JJᵀ + μ²I)⁻¹ (eq. 8) near singularities.

Nakamura & Hanafusa's damped least squares: μ² = μ_max² (1 − (σ_min/σ_0)²)
when the smallest singular value σ_min of J falls below the threshold σ_0,
and μ = 0 otherwise. The rate J̇⁺ treats μ as constant, exact for μ = 0
(SPEC §3). With damping on, the identities (19)-(25) hold only approximately;
the controller reports when that happens. The arithmetic is compiled
(control/law/kernels.py: pseudo_inverse, pseudo_inverse_rate).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Damping:
    """σ_0 (m/rad): damping starts below it; μ_max (m/rad): damping at σ_min = 0."""

    threshold: float = 0.02
    max_damping: float = 0.02
