"""An exact dense QP solver for the safety filter (compiled): Goldfarb–Idnani's dual method.

    minimise ½ yᵀ H y   subject to   C y >= d        (H symmetric positive definite)

The dual active-set method (Goldfarb & Idnani 1983, the algorithm of
quadprog) starts from the unconstrained minimum y = 0, adds the most violated
constraint, and moves primal and dual variables along exact step directions,
dropping a constraint whose multiplier would turn negative; every iterate is
optimal for the constraints in its active set, so it ends, after finitely many
steps, at the exact optimum or with a proof of infeasibility (a violated
constraint that no step can reach). With at most a few dozen rows in 7 to 20
variables the step directions are solved densely each step,

    z = H⁻¹(I − N (NᵀH⁻¹N)⁻¹ NᵀH⁻¹) n_p,   r = (NᵀH⁻¹N)⁻¹ NᵀH⁻¹ n_p

(N the active normals), from H⁻¹N and NᵀH⁻¹N, which gain or lose a column (and a row) as
a constraint enters or leaves the active set. Nearly dependent rows (two obstacles
pinching a link) make those directions ill-conditioned and let active rows drift; so an
answer is returned as OPTIMAL only after every row, active or not, is checked, and is
otherwise reported INFEASIBLE (the filter then goes to its next stage). Tests hold it to
Drake's Clarabel on random problems and on such a pinch.
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.common.jit import jit
from lwa4_drake.common.linalg import dot, mv, spd_solve

OPTIMAL, INFEASIBLE = 0, 1
#: A constraint counts as violated below this (relative to its normal's size).
VIOLATION_TOLERANCE = 1e-12
#: The answer is accepted as optimal only if every row holds to this (relative to 1 + |d|).
ACCEPT_TOLERANCE = 1e-8


@jit
def solve_qp(H: np.ndarray, C: np.ndarray, d: np.ndarray):
    """(y, status, active count): status OPTIMAL or INFEASIBLE (y is then the last iterate)."""
    n, rows = H.shape[0], C.shape[0]
    H_inv = np.linalg.inv(H)
    y = np.zeros(n)
    active = np.empty(n, dtype=np.int64)
    in_active = np.zeros(rows, dtype=np.bool_)
    u = np.zeros(n)
    HN = np.zeros((n, n))  # H⁻¹N and NᵀH⁻¹N of the active normals N, kept as they change
    G = np.zeros((n, n))
    na = 0
    scale = np.empty(rows)
    for i in range(rows):
        scale[i] = max(np.sqrt(dot(C[i], C[i])), 1e-300)
    for _ in range(10 * (rows + n) + 10):
        slack = mv(C, y) - d
        p, worst = -1, 0.0
        for i in range(rows):
            if not in_active[i] and slack[i] < -VIOLATION_TOLERANCE * scale[i] and \
                    slack[i] / scale[i] < worst:
                p, worst = i, slack[i] / scale[i]
        if p < 0:  # optimal, once every row (the active ones too) is checked
            for i in range(rows):
                if slack[i] < -ACCEPT_TOLERANCE * (1.0 + abs(d[i])):
                    return y, INFEASIBLE, na  # nearly dependent rows: the iterate drifted
            return y, OPTIMAL, na
        n_p = C[p]
        u_p = 0.0
        Hn = mv(H_inv, n_p)
        while True:
            b = np.zeros(na)  # NᵀH⁻¹n_p
            for j in range(na):
                b[j] = dot(HN[:, j], n_p)
            r = spd_solve(G, b)
            z = Hn.copy()
            for j in range(na):
                z -= r[j] * HN[:, j]
            t1, k = np.inf, -1
            for j in range(na):
                if r[j] > 1e-14 and u[j] / r[j] < t1:
                    t1, k = u[j] / r[j], j
            zn = dot(z, n_p)
            t2 = np.inf
            # With n constraints active every normal lies in their span: no primal step.
            if na < n and zn > 1e-10 * dot(n_p, Hn):
                t2 = -(dot(n_p, y) - d[p]) / zn
            t = min(t1, t2)
            if t == np.inf:
                return y, INFEASIBLE, na
            if t2 < np.inf:
                y = y + t * z
            for j in range(na):
                u[j] -= t * r[j]
            u_p += t
            if t2 <= t1:
                active[na], u[na] = p, u_p
                in_active[p] = True
                HN[:, na] = Hn
                for j in range(na):
                    G[na, j] = G[j, na] = b[j]
                G[na, na] = dot(Hn, n_p)
                na += 1
                break
            in_active[active[k]] = False
            for j in range(k, na - 1):  # drop the constraint whose multiplier reached zero
                active[j], u[j] = active[j + 1], u[j + 1]
                HN[:, j] = HN[:, j + 1]
            for j in range(k, na - 1):  # and its row and column of NᵀH⁻¹N
                G[j, :na] = G[j + 1, :na]
            for j in range(k, na - 1):
                G[:na, j] = G[:na, j + 1]
            na -= 1
    return y, INFEASIBLE, na
