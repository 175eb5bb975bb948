"""The arm's joint limits and the path's, as barrier rows C x >= d of the safety filter
(compiled; SPEC §10).

x = [Δ (the active joints' change of q̈); δs (the change of the path acceleration, if the
path is scaled)]. acc = q̈_nom + δ is the acceleration the plant has at Δ = 0. Each
function writes its rows from row r on and returns the next free row.

* Joint speed, first order: d/dt(v ∓ q̇) + k_v (v ∓ q̇) >= 0 for the limit v.
* Joint position, second order (an exponential CBF on h = q_max − q and q − q_min):
  ḧ + k₁ ḣ + k₀ h >= 0. With k₁ <= k_v the position rows never ask for more than the
  speed rows allow. Between two samples the 1 ms hold lets a joint go a little past a
  row: the speed target is 0.98 v_max (SPEC §10: it held within 1 %).
* On an arm whose model is not exact the joint realizes q̈ + ε, not q̈. A steady ε leaves
  the position row at h = −ε/k₀ and the speed row at v + ε/k_v, the limit crossed. Both
  rows are therefore written on acc + ε̂, the error the filter has measured
  (acceleration_error.py), where ε̂ pushes the joint towards that row's limit: an upper
  row takes max(ε̂, 0), a lower row min(ε̂, 0), so a measured error never loosens a row.
  With ε̂ = 0 (an exact model) the rows are those above.
* Path: s >= 0 as ṡ's own exponential CBF (the path may back off to its start, not
  past it), and δs <= 0 unless that barrier needs more: the filter may brake the
  path, never hurry it; the schedule (control/path_scaling.py) resumes on its own.
  Only a clearance row is a reason to back off: without one, a path going forward may
  slow and stop (ṡ + s̈h >= 0) but not reverse, and one backing off may not back off
  faster (s̈ >= 0; the schedule brings it forward again at its own acceleration).
  (Otherwise a path at rest at its end "backs off" to cancel the law's last correction
  along it, when a joint limit makes that cheaper.)
"""

from __future__ import annotations

from lwa4_drake.common.jit import jit


@jit
def joint_speed_rows(C, d, r, acc, qdot, active, limits, gain, error):
    """|q̇_j| <= limits_j for each active joint j (two rows each), on acc + the measured
    acceleration error where it pushes towards the limit (module docstring)."""
    for c in range(active.size):
        j = active[c]
        C[r, c], C[r + 1, c] = -1.0, 1.0
        d[r] = acc[j] + max(error[j], 0.0) - gain * (limits[j] - qdot[j])
        d[r + 1] = -acc[j] - min(error[j], 0.0) - gain * (limits[j] + qdot[j])
        r += 2
    return r


@jit
def joint_position_rows(C, d, r, acc, q, qdot, active, lower, upper, k0, k1, error):
    """lower_j <= q_j <= upper_j for each active joint j (two rows each), on acc + the
    measured acceleration error where it pushes towards the limit (module docstring)."""
    for c in range(active.size):
        j = active[c]
        C[r, c], C[r + 1, c] = -1.0, 1.0
        d[r] = acc[j] + max(error[j], 0.0) + k1 * qdot[j] - k0 * (upper[j] - q[j])
        d[r + 1] = -acc[j] - min(error[j], 0.0) - k1 * qdot[j] - k0 * (q[j] - lower[j])
        r += 2
    return r


@jit
def path_rows(C, d, r, column, s, s_dot, s_ddot_nominal, k0, k1, may_reverse, period):
    """s >= 0 (and, unless `may_reverse`, no new or faster reverse) and δs <= max(0, the
    least δs those ask for), on x[column] = δs."""
    least = -k1 * s_dot - k0 * s - s_ddot_nominal
    if not may_reverse:  # forward: it may stop, not turn; backing off: not any faster
        least = max(least, (-s_dot / period if s_dot >= 0.0 else 0.0) - s_ddot_nominal)
    C[r, column], d[r] = 1.0, least
    C[r + 1, column], d[r + 1] = -1.0, -max(0.0, least)
    return r + 2
