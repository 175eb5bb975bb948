"""The tracker of an observed point, and the bound of its error.

Each coordinate of each tracked point is an α-β filter: a constant-velocity Kalman filter at
its steady state (Kalata's α-β; Bar-Shalom, Li & Kirubarajan, *Estimation with Applications
to Tracking and Navigation*, 2001, §6.5). Per frame interval T = 1/rate, predict
x⁻ = F(T) x with x = [p, v] and F(τ) = [[1, τ], [0, 1]], then correct with the frame's
position z: x = x⁻ + K (z − p⁻), K = [α, β/T]. The gains are the Kalman filter's steady
state for measurement noise R = σ² and continuous white-noise acceleration of intensity
q = a_max² T (ibid. §6.2.2: √(qT) is the velocity change a manoeuvre of a_max makes in a
frame). A constant-acceleration filter would output an acceleration, which the safety filter
could use; but from 3 mm of noise at 30 Hz the acceleration's own noise is σ·√6·rate² ≈ 7 m/s²,
more than a feeding motion's, so the tracker outputs none and the margin covers it.

Why steady-state gains and not the time-varying filter: the error bound below then depends
on the prediction horizon τ alone, not on the history, and the filter is the one a real
tracker at a fixed rate settles into within a few frames (a track starts at its first frame,
velocity 0).

The error e = x_true − x̂ after the k-th correction, with A = (I − KH) F(T):

    e_k = Σ_j A^j (I − KH) g_{k−j}  −  Σ_j A^j K n_{k−j},

g the truth's own drift over a frame, [½T², T]·a for an acceleration a held over it (a body's
minimum-jerk strokes change theirs over tenths of a second, several frames), n the noise.
Predicted τ after the frame's capture, p̂(τ) = p + v τ, the error is [1, τ] e_k plus the
acceleration within τ, ≤ ½ a_max τ². Its two parts:

* noise, Gaussian with variance σ_n²(τ) = [1, τ] P_n [1, τ]ᵀ, P_n = Σ_j A^j K R Kᵀ A^jᵀ;
* acceleration, bounded for any |a| ≤ a_max: a_max (Σ_j |[1, τ] A^j (I − KH) g₁| + ½τ²),
  g₁ = [½T², T].

The margin is z σ_n(τ) + that bound: the clearance the safety filter adds (ISO/TS 15066's
Z_d and the reaction part of S_h; docs/guide/perception.md). A dropped
frame lengthens τ, which the margin follows; the gains stay those of T.

A point known not to move (a fixture of the scene's map) is not given this tracker: its
Kalman filter has no process noise, its gain after k frames is 1/k, and its estimate is the
mean of its frames, at rest, with error σ/√k whatever τ (`static_correct`,
`static_margin`). The α-β tracker of a person's accelerations would turn the noise into a
velocity (of σ_n's rate, some 0.05 m/s at 3 mm and 30 Hz) that steps at every frame, and the
safety filter's barrier (k₁ = 2√k₀ = 100/s) into steps of some 10 m/s² in the commanded
acceleration: joints that reverse at the frame rate, which friction and a payload the
controller does not know (and its disturbance observer's lag) turn into speeds past the
URDF's.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

#: The error sums stop where a term is this small against the first (A is stable: its
#: spectral radius is below 1 for any α, β of a steady-state Kalman filter).
SUM_TOLERANCE = 1e-12
#: ... or at this many terms.
MAX_SUM_TERMS = 1_000_000
#: Riccati iterations for the steady state (it converges in tens).
RICCATI_ITERATIONS = 2000


@dataclass(frozen=True)
class TrackerDesign:
    """The α-β tracker of frames every `period` (s) with noise σ = `noise` (m, per
    coordinate), designed for accelerations up to `max_acceleration` (m/s²)."""

    period: float
    noise: float
    max_acceleration: float
    alpha: float
    beta: float
    #: P_n (2 × 2, [p, v]): the error covariance from the noise alone, just after a frame.
    noise_covariance: np.ndarray
    #: (terms, 2): the rows A^j (I − KH) g₁ of the acceleration's error response.
    lag_response: np.ndarray

    @classmethod
    @functools.cache  # (its Riccati iterations take some 15 ms; a run designs a dozen)
    def design(cls, period: float, noise: float, max_acceleration: float) -> TrackerDesign:
        """The steady-state design (the designs are immutable: one a setting, shared)."""
        T, R = period, noise * noise
        F = np.array([[1.0, T], [0.0, 1.0]])
        q = max_acceleration ** 2 * T
        Q = q * np.array([[T ** 3 / 3, T ** 2 / 2], [T ** 2 / 2, T]])
        P = np.diag([R, (max_acceleration * T) ** 2 + R / T ** 2])
        for _ in range(RICCATI_ITERATIONS):
            prior = F @ P @ F.T + Q
            K = prior[:, 0] / (prior[0, 0] + R)
            P = prior - np.outer(K, prior[0])
        I_KH = np.eye(2) - np.outer(K, [1.0, 0.0])
        A = I_KH @ F
        noise_covariance = np.zeros((2, 2))
        lag_response = []
        term, drift = np.outer(K, K) * R, I_KH @ np.array([0.5 * T * T, T])
        first = np.abs(drift).max(), np.abs(term).max()
        while len(lag_response) < MAX_SUM_TERMS and (
                np.abs(drift).max() > SUM_TOLERANCE * first[0]
                or np.abs(term).max() > SUM_TOLERANCE * first[1]):
            noise_covariance += term
            lag_response.append(drift)
            term, drift = A @ term @ A.T, A @ drift
        lag_response = np.array(lag_response)
        noise_covariance.flags.writeable = lag_response.flags.writeable = False  # (shared)
        return cls(T, noise, max_acceleration, float(K[0]), float(K[1] * T), noise_covariance,
                   lag_response)

    def noise_sigma(self, tau: float) -> float:
        """σ_n(τ) (m): the noise's part of the error, τ after the last frame's capture."""
        h = np.array([1.0, tau])
        return float(np.sqrt(h @ self.noise_covariance @ h))

    def lag_per_acceleration(self, tau: float) -> float:
        """The acceleration's part of the error per m/s² of the bound (s²)."""
        return float(np.abs(self.lag_response @ [1.0, tau]).sum()) + 0.5 * tau * tau

    def lag_bound(self, tau: float, max_acceleration: float) -> float:
        """The acceleration's part (m), for any |a| <= max_acceleration."""
        return max_acceleration * self.lag_per_acceleration(tau)

    def margin(self, tau: float, sigmas: float, max_acceleration: float | np.ndarray
               ) -> float | np.ndarray:
        """z σ_n(τ) + the acceleration bound (m), z = `sigmas`; per point for an array of
        bounds (each part's own: person/motion_bounds.py)."""
        return sigmas * self.noise_sigma(tau) + max_acceleration * self.lag_per_acceleration(tau)

    def correct(self, position: np.ndarray, velocity: np.ndarray, elapsed: float,
                measured: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The track predicted over `elapsed` (s) to a frame and corrected by it."""
        return alpha_beta_correct(position, velocity, elapsed, measured, self.alpha,
                                  self.beta / self.period)


def alpha_beta_correct(position: np.ndarray, velocity: np.ndarray, elapsed: float,
                       measured: np.ndarray, alpha: float | np.ndarray,
                       beta_rate: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x⁻ = F(elapsed) x, then x = x⁻ + [α, β/T] (z − p⁻): the gains per coordinate or shared."""
    predicted = position + velocity * elapsed
    residual = measured - predicted
    return predicted + alpha * residual, velocity + beta_rate * residual


def static_correct(position: np.ndarray, frames: int, measured: np.ndarray) -> np.ndarray:
    """The estimate of a point known to be at rest after its `frames`-th frame, `measured`:
    the running mean (the Kalman filter without process noise, gain 1/k)."""
    return position + (measured - position) / frames


def static_margin(frames: int, noise: float, sigmas: float) -> float:
    """z σ/√k (m): the mean of k frames of noise σ, at z = `sigmas`."""
    return sigmas * noise / np.sqrt(frames)
