"""The acceleration error the arm's model leaves, as the safety filter measures it.

The filter's rows assume that the joints accelerate as it commands: q̈ (eq. 11 and the
filter's change, held for the control period h). On a real arm the plant realizes
q̈ + ε: a payload, friction, or what a disturbance observer has not yet caught
(control/law/disturbance_observer.py). ε is large where the inertia is small: the LWA4's
joint 5 (M₅₅ ≈ 6e-3 kg·m²), left 1 % of a 1 N·m Coulomb friction, accelerates 1.6 rad/s² off
its model. A steady ε leaves the joint position barrier at h = −ε/k₀, past the URDF's range
(at the `real_arm` preset's k₀ = 4/s², 1 rad/s² is 0.25 rad), and the speed row at
v_max + ε/k_v. (Scene 26 of the 200-scene campaign at default+identified: ε₅ grew to
−1.5 rad/s² as joint 5 crept into its lower limit, and it ended 0.13 rad past it.)

Each period the filter compares the speed the arm reached with the one it commanded,

    e_k = (q̇_k − q̇_{k−1}) / (t_k − t_{k−1}) − q̈_{k−1},    ε̂ ← ε̂ + (h / T)(e_k − ε̂),

a first-order low-pass of time constant T; q̈_{k−1} is the acceleration the plant has on the
model at the torque the filter sent, clipped at the efforts as the plant clips it
(kernels.py), and t_k − t_{k−1} is a period, or more where the hardware path skipped late
ticks (the station holds the last command). The joint limit rows hold on q̈ + ε̂ where ε̂
pushes towards the limit (limits.py). The guarantee covers what the estimate follows: with
|ε − ε̂| <= Δ, the position rows leave at most Δ/k₀ past the range and the speed rows Δ/k_v
past the speed target; an error that changes within T (a joint reversing against Coulomb
friction) is what Δ still holds. ε̂ is measured, not modelled: it adds no model of its own.
With a command delay of d periods (model_error.control_delay, or a late bus), e_k also holds
the command's change over d periods, −d h dq̈/dt for a smooth command: no steady bias.
"""

from __future__ import annotations

import numpy as np


def measured_error(estimate: np.ndarray, qdot: np.ndarray, previous_qdot: np.ndarray,
                   previous_command: np.ndarray, elapsed: float, gain: float) -> np.ndarray:
    """ε̂ one update on: the realized acceleration (q̇ − q̇_prev)/elapsed against the
    commanded one, low-passed with gain h/T (module docstring)."""
    realized = (qdot - previous_qdot) / elapsed
    return estimate + gain * (realized - previous_command - estimate)
