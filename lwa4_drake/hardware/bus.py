"""The LCM bus of one run: a DrakeLcm a channel, each on a UDP port of its own, whose
channel names carry the run's own suffix; checked at start by a probe round trip; and the
bounded wait every receive goes through.

A port a channel: this LCM (Drake 1.51.1's) loses a message that reaches a socket just after
another one (measured here: 1 in 3 of the second messages of back-to-back pairs; a process's
own multicast comes back to its socket too, so a station that publishes a status lost the
command that followed it). On ports of their own, 50 pairs of 50 arrived.

LCM fails silently without a multicast route (SPEC §12): it prints a paragraph on stderr,
then every call succeeds and nothing arrives; a process's own messages still reach it. So
the probe goes between two DrakeLcm instances (two sockets), and its failure is one line
that names the fix.
"""

from __future__ import annotations

import contextlib
import os
import re
import time
from collections.abc import Callable, Iterator

from drake import lcmt_scope
from pydrake.lcm import DrakeLcm, DrakeLcmParams

from lwa4_drake.common.errors import ScenarioError

DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"
STATUS_CHANNEL = "LWA4_STATUS"
COMMAND_CHANNEL = "LWA4_COMMAND"
SKELETON_CHANNEL = "LWA4_SKELETON"
#: Each camera's frames (perception/camera.py), by camera name.
CAMERA_CHANNELS = {"body": "LWA4_BODY_CAMERA", "face": "LWA4_FACE_CAMERA"}
#: Each channel's port, after the URL's own (the status's).
PORT_OFFSETS = {STATUS_CHANNEL: 0, COMMAND_CHANNEL: 1, SKELETON_CHANNEL: 2,
                CAMERA_CHANNELS["body"]: 3, CAMERA_CHANNELS["face"]: 4}
PROBE_CHANNEL = "LWA4_PROBE"
#: LCM waits in whole milliseconds; below one, a wait polls, sleeping this long between
#: polls (s): a process at real-time priority leaves its core to the kernel's network work
#: (loopback delivery runs in softirq: a hot spin at SCHED_FIFO starved it, and no command
#: reached the station; measured).
POLL_SLEEP_S = 20e-6
#: How long the start's probe waits for its own message to come back (s).
PROBE_TIMEOUT_S = 1.0
NO_ROUTE = ("LCM delivers nothing on {url}: no multicast route; add one with `ip route add "
            "224.0.0.0/4 dev lo` (or run in a namespace of its own: lwa4-sim run --over-lcm "
            "--netns)")


class BusError(ScenarioError):
    """The bus cannot carry the run (no multicast route, a peer that never answers)."""


@contextlib.contextmanager
def quiet_stderr() -> Iterator[None]:
    """fd 2 to /dev/null: LCM's C library prints its multi-line warnings there."""
    saved = os.dup(2)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def channel_url(url: str, channel: str) -> str:
    """`url` with its port moved by the channel's offset."""
    match = re.fullmatch(r"(udpm://[^:/?]+:)(\d+)(.*)", url)
    if match is None:
        raise BusError(f"{url}: not an LCM udpm://GROUP:PORT URL")
    return f"{match[1]}{int(match[2]) + PORT_OFFSETS[channel]}{match[3]}"


class Bus:
    """The run's DrakeLcm instances, one a channel (`bus[channel]`)."""

    def __init__(self, url: str, suffix: str) -> None:
        """Open them, after a probe round trip through a second instance on the status's
        port; BusError if the probe does not come back."""
        def open_one(channel: str) -> DrakeLcm:
            params = DrakeLcmParams()
            params.lcm_url, params.channel_suffix = channel_url(url, channel), suffix
            return DrakeLcm(params)

        with quiet_stderr():
            self.lcms = {channel: open_one(channel) for channel in PORT_OFFSETS}
            probe_sender = open_one(STATUS_CHANNEL)
            arrived: list[bytes] = []
            receiver = self.lcms[STATUS_CHANNEL]
            receiver.Subscribe(PROBE_CHANNEL, arrived.append)
            probe = lcmt_scope()
            probe.utime, probe.size, probe.value = os.getpid(), 0, []
            probe_sender.Publish(PROBE_CHANNEL, probe.encode())
            deadline = time.perf_counter() + PROBE_TIMEOUT_S
            while not arrived and time.perf_counter() < deadline:
                receiver.HandleSubscriptions(5)
        if not arrived:
            raise BusError(NO_ROUTE.format(url=url))

    def __getitem__(self, channel: str) -> DrakeLcm:
        return self.lcms[channel]

    def wait_until(self, channels: list[str], done: Callable[[], bool], timeout: float,
                   slice_ms: int = 5) -> bool:
        """Handle the `channels`' messages until `done()` or `timeout` (s of wall time) has
        passed; the first channel's wait blocks, the others' are polled before each check
        (what was sent before the first channel's message is in hand when it wakes)."""
        first, *others = (self.lcms[c] for c in channels)
        deadline = time.perf_counter() + timeout
        while True:
            for lcm in others:
                lcm.HandleSubscriptions(0)
            if done():
                return True
            left = deadline - time.perf_counter()
            if left <= 0:
                return False
            if (wait_ms := min(slice_ms, int(left * 1000))) > 0:
                first.HandleSubscriptions(wait_ms)
            elif first.HandleSubscriptions(0) == 0:
                time.sleep(min(left, POLL_SLEEP_S))


def utime(t: float) -> int:
    """A message's utime for simulated time t (µs, truncated as Drake's senders do)."""
    return int(t * 1e6)


def matches(message_utime: int, t: float) -> bool:
    """Whether a message's utime stamps simulated time t (truncation: within ±1 µs)."""
    return abs(message_utime - t * 1e6) <= 1.0
