"""The hardware path's pieces that need no bus: the controller's hand-packed command and its
status reader against Drake's LCM types, and the run's report of a process that failed."""

from __future__ import annotations

import numpy as np
import pytest
from drake import lcmt_iiwa_command, lcmt_iiwa_status

from lwa4_drake.hardware.messages import command_bytes, status_utime
from lwa4_drake.hardware.over_lcm import error_lines


@pytest.mark.parametrize("n", [6, 7])
def test_command_bytes_are_the_types_own_encoding(n):
    rng = np.random.default_rng(n)
    for utime in (0, 1, 21_999_000, 2**40 + 3):
        position, torque = rng.normal(0, 2, n), rng.normal(0, 50, n)
        torque[0] = -0.0  # a sign the packing must keep
        message = lcmt_iiwa_command()
        message.utime, message.num_joints, message.joint_position = utime, n, list(position)
        message.num_torques, message.joint_torque = n, list(torque)
        data = command_bytes(utime, position, torque)
        assert data == message.encode()
        decoded = lcmt_iiwa_command.decode(data)
        assert decoded.utime == utime and list(decoded.joint_torque) == list(torque)


def test_status_utime_reads_the_status_and_refuses_another_type():
    status = lcmt_iiwa_status()
    status.utime, status.num_joints = 123_456_789, 7
    for field in ("joint_position_measured", "joint_velocity_estimated",
                  "joint_position_commanded", "joint_position_ipo", "joint_torque_measured",
                  "joint_torque_commanded", "joint_torque_external"):
        setattr(status, field, [0.5] * 7)
    assert status_utime(status.encode()) == 123_456_789
    with pytest.raises(ValueError, match="not an lcmt_iiwa_status"):
        status_utime(command_bytes(5, np.zeros(7), np.zeros(7)))


def test_each_failed_process_reports_its_own_last_line():
    """A station that ended with an error and a controller killed by a signal: each says its
    own line (the station's line was once given as the controller's, and a station that
    failed first raised a NameError)."""
    station = b"starting\nlwa4-sim: error: no command within station.start_timeout (60 s)\n"
    assert error_lines([("station", 2, station), ("controller", 0, b"")]) == \
        "station: lwa4-sim: error: no command within station.start_timeout (60 s)"
    assert error_lines([("station", 0, b"fine\n"), ("controller", -9, b"")]) == \
        "controller: exit status -9"
    traceback = b"Traceback (most recent call last):\n  File x\nValueError: bad\n"
    assert error_lines([("station", 1, b"a failed run\n"), ("controller", 1, traceback)]) == \
        "controller: ValueError: bad"
