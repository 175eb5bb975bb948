"""Objective vectors g for the null-space sub-task (Sections 4.3, 5).

Every objective here has the form

    g = Σ_ij φ(d_ij) J_ciᵀ û_ij                                     (17)

with a scalar weight φ of the distance:

* exponential (the paper's new method, eq. 18): φ = v_m exp(−d/λ). For
  d <= 0 (touching or inside) φ saturates at v_m, as the paper intends.
* the earlier methods, as gradients g = k ∇f (eq. 16) with ∇d = J_cᵀ û:
  distance_sum      f = Σ d   [12], maximised:  φ = k
  distance_squared  f = Σ d²  [13], maximised:  φ = 2 k d
  reciprocal        f = Σ 1/d [14], minimised:  φ = k / d²
  with d replaced by max(d, floor) where it would make φ vanish or blow up.

û points from the obstacle to the critical point: the link is pushed away
(the paper's text says the opposite, which would pull it in; SPEC §4). The
rate ġ = Σ φ'(d) ḋ J_cᵀû + φ d/dt(J_cᵀû) follows by the product rule (g
depends on q only). The arithmetic is compiled (control/objective/kernels.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from lwa4_drake.control.objective import kernels


class Objective(str, Enum):
    EXPONENTIAL = "exponential"
    RECIPROCAL = "reciprocal"
    DISTANCE_SUM = "distance_sum"
    DISTANCE_SQUARED = "distance_squared"

    @property
    def code(self) -> int:
        """The kernel's code for this objective (control/objective/kernels.py)."""
        return {Objective.EXPONENTIAL: kernels.EXPONENTIAL, Objective.RECIPROCAL:
                kernels.RECIPROCAL, Objective.DISTANCE_SUM: kernels.DISTANCE_SUM,
                Objective.DISTANCE_SQUARED: kernels.DISTANCE_SQUARED}[self]


@dataclass(frozen=True)
class DistanceWeight:
    """φ(d) and dφ/dd of one objective, for a gain k.

    The gain is v_m for the exponential objective and k of (16) for the others;
    `decay_length` is λ (exponential only); `floor` (m) bounds d from below in
    the reciprocal and squared objectives.
    """

    objective: Objective
    decay_length: float = 1.0
    floor: float = 1e-3

    def __call__(self, d: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
        d = np.asarray(d, dtype=float)
        values = np.array([kernels.weight(self.objective.code, float(x), k, self.decay_length,
                                          self.floor) for x in d.ravel()], dtype=float)
        values = values.reshape(d.shape + (2,))
        return values[..., 0], values[..., 1]

    def matched_gain(self, d0: float, escape_velocity: float) -> float:
        """k giving the same escape speed at distance d0 as v_m exp(−d0/λ) (fair comparison)."""
        exponential = DistanceWeight(Objective.EXPONENTIAL, self.decay_length, self.floor)
        target = exponential(np.array([d0]), escape_velocity)[0][0]
        return float(target / self(np.array([d0]), 1.0)[0][0])
