"""Small dense products as plain loops (compiled).

Inside numba, `@` on arrays calls BLAS, whose per-call overhead (about a
microsecond) dwarfs the arithmetic of 3×7 and 7×7 matrices; these loops are
what the kernels use instead.
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.common.jit import jit


@jit
def mm(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A B."""
    rows, inner, cols = A.shape[0], A.shape[1], B.shape[1]
    out = np.zeros((rows, cols))
    for i in range(rows):
        for k in range(inner):
            a = A[i, k]
            for j in range(cols):
                out[i, j] += a * B[k, j]
    return out


@jit
def mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A x."""
    out = np.zeros(A.shape[0])
    for i in range(A.shape[0]):
        s = 0.0
        for k in range(A.shape[1]):
            s += A[i, k] * x[k]
        out[i] = s
    return out


@jit
def dot(a: np.ndarray, b: np.ndarray) -> float:
    s = 0.0
    for i in range(a.size):
        s += a[i] * b[i]
    return s


@jit
def symmetric_min_eigenvalue(A: np.ndarray) -> float:
    """The smallest eigenvalue of a symmetric 1×1, 2×2 or 3×3 matrix, in closed form
    (3×3: the trigonometric solution of the characteristic cubic, Smith 1961)."""
    m = A.shape[0]
    if m == 1:
        return A[0, 0]
    if m == 2:
        half_trace, half_gap = 0.5 * (A[0, 0] + A[1, 1]), 0.5 * (A[0, 0] - A[1, 1])
        return half_trace - np.sqrt(half_gap * half_gap + A[0, 1] * A[0, 1])
    off = A[0, 1] ** 2 + A[0, 2] ** 2 + A[1, 2] ** 2
    if off == 0.0:
        return min(A[0, 0], min(A[1, 1], A[2, 2]))
    mean = (A[0, 0] + A[1, 1] + A[2, 2]) / 3.0
    spread = np.sqrt(((A[0, 0] - mean) ** 2 + (A[1, 1] - mean) ** 2 + (A[2, 2] - mean) ** 2
                      + 2.0 * off) / 6.0)
    B = (A - mean * np.eye(3)) / spread
    half_det = 0.5 * (B[0, 0] * (B[1, 1] * B[2, 2] - B[1, 2] * B[2, 1])
                      - B[0, 1] * (B[1, 0] * B[2, 2] - B[1, 2] * B[2, 0])
                      + B[0, 2] * (B[1, 0] * B[2, 1] - B[1, 1] * B[2, 0]))
    angle = np.arccos(min(1.0, max(-1.0, half_det))) / 3.0
    return mean + 2.0 * spread * np.cos(angle + 2.0 * np.pi / 3.0)


@jit
def inverse(A: np.ndarray) -> np.ndarray:
    """A⁻¹ of a 1×1, 2×2 or 3×3 matrix by its adjugate (larger: LAPACK)."""
    m = A.shape[0]
    if m == 1:
        return np.array([[1.0 / A[0, 0]]])
    if m == 2:
        det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        return np.array([[A[1, 1], -A[0, 1]], [-A[1, 0], A[0, 0]]]) / det
    if m > 3:
        return np.linalg.inv(A)
    adj = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            r0, r1 = (j + 1) % 3, (j + 2) % 3
            c0, c1 = (i + 1) % 3, (i + 2) % 3
            adj[i, j] = A[r0, c0] * A[r1, c1] - A[r0, c1] * A[r1, c0]
    det = A[0, 0] * adj[0, 0] + A[0, 1] * adj[1, 0] + A[0, 2] * adj[2, 0]
    if det == 0.0:
        raise np.linalg.LinAlgError("Matrix is singular to machine precision.")
    return adj / det


@jit
def spd_solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A⁻¹b for a symmetric positive definite A (its leading m×m block, m = b.size) by
    Cholesky; LAPACK's LU if a pivot is not positive (A numerically singular)."""
    m = b.size
    L = np.zeros((m, m))
    for i in range(m):
        for j in range(i + 1):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if s <= 0.0:
                    return np.linalg.solve(A[:m, :m].copy(), b)
                L[i, i] = np.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    x = b.copy()
    for i in range(m):  # L w = b
        for k in range(i):
            x[i] -= L[i, k] * x[k]
        x[i] /= L[i, i]
    for i in range(m - 1, -1, -1):  # Lᵀ x = w
        for k in range(i + 1, m):
            x[i] -= L[k, i] * x[k]
        x[i] /= L[i, i]
    return x
