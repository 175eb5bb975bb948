"""Numpy forward kinematics from the paper's Table 1 (standard DH).

This is the independent reference the tests hold Drake's model to: it shares
nothing with the URDF but the numbers of Table 1.
"""

from __future__ import annotations

import numpy as np

#: Table 1 of the paper: (d_i [m], a_i [m], alpha_i [rad]) for i = 1..7; theta_i = q_i.
DH_TABLE: tuple[tuple[float, float, float], ...] = (
    (0.3, 0.0, np.pi / 2),
    (0.0, 0.0, -np.pi / 2),
    (0.328, 0.0, np.pi / 2),
    (0.0, 0.0, -np.pi / 2),
    (0.317248, 0.0, np.pi / 2),
    (0.0, 0.0, -np.pi / 2),
    (0.0, 0.0, 0.0),
)

#: Tool point on z7 from the wrist centre: the LWA4D flange (SPEC §1).
TOOL_OFFSET_M = 0.0824


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """T = Rz(theta) Tz(d) Tx(a) Rx(alpha), as a 4x4 homogeneous matrix."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_frames(q: np.ndarray) -> list[np.ndarray]:
    """World poses of DH frames 0..7 (frame 0 is the base) at joint angles q."""
    frames = [np.eye(4)]
    for theta, (d, a, alpha) in zip(np.asarray(q, dtype=float), DH_TABLE, strict=True):
        frames.append(frames[-1] @ dh_transform(theta, d, a, alpha))
    return frames


def tool_position(q: np.ndarray, tool_offset: float = TOOL_OFFSET_M) -> np.ndarray:
    """Tool point in the world: tool_offset along z7 from the origin of DH frame 7."""
    frame7 = dh_frames(q)[-1]
    return frame7[:3, 3] + tool_offset * frame7[:3, 2]
