"""What the station accepts as a command: Drake's lcmt_iiwa_command (the message Drake's
hardware_sim gives arms other than the iiwa: 7 joint positions and 7 torques), with the
right joint counts, finite, and each torque within the joint's effort. A command that
is not is refused and counted, never applied.

The controller's side of the two messages, on its tick's path: the command's bytes in one
struct.pack (the type's own encode packs field by field, some 10 µs a tick; a test holds the
bytes equal), and a status's utime read without decoding its five arrays."""

from __future__ import annotations

import functools
import struct
from dataclasses import dataclass

import numpy as np
from drake import lcmt_iiwa_command, lcmt_iiwa_status

#: A message's bytes begin with its type's 8-byte fingerprint; lcmt_iiwa_status's utime, an
#: int64, follows.
_STATUS_UTIME = struct.Struct(">8sq")


@dataclass
class Command:
    utime: int
    torque: np.ndarray | None  # None: refused
    refusal: str = ""  # why, when refused


def read_command(data: bytes, effort: np.ndarray) -> Command:
    """Decode and check one command message against the joints' `effort` (N·m)."""
    try:
        message = lcmt_iiwa_command.decode(data)
    except Exception:  # noqa: BLE001 - any bytes may come off a bus
        return Command(-1, None, "undecodable")
    n = len(effort)
    torque = np.asarray(message.joint_torque, dtype=float)
    if message.num_torques != n or torque.shape != (n,):
        return Command(message.utime, None, "joint_count")
    if not np.all(np.isfinite(torque)):
        return Command(message.utime, None, "not_finite")
    if np.any(np.abs(torque) > effort):
        return Command(message.utime, None, "beyond_effort")
    return Command(message.utime, torque)


@functools.cache
def _command_layout(n: int) -> struct.Struct:
    """lcmt_iiwa_command of n joints and n torques: utime, n, positions, n, torques."""
    return struct.Struct(f">8sqi{n}di{n}d")


def command_bytes(utime: int, position: np.ndarray, torque: np.ndarray) -> bytes:
    """An lcmt_iiwa_command with `utime`, the joint positions and the torques, encoded."""
    n = len(position)
    return _command_layout(n).pack(lcmt_iiwa_command._get_packed_fingerprint(), utime, n,
                                   *position.tolist(), len(torque), *torque.tolist())


def status_utime(data: bytes) -> int:
    """The utime of an encoded lcmt_iiwa_status (ValueError if it is not one)."""
    fingerprint, utime = _STATUS_UTIME.unpack_from(data)
    if fingerprint != lcmt_iiwa_status._get_packed_fingerprint():
        raise ValueError("not an lcmt_iiwa_status")
    return utime
