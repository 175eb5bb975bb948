"""The scenario's station: the timeouts of the hardware path, where the controller runs as a
process of its own and talks LCM to a simulated station (hardware/; the hardware path
guide)."""

from dataclasses import dataclass

from lwa4_drake.simulation.scenario.checks import RangeCheck

#: The longest a process may be told to wait for the other (s of wall time).
MAX_WAIT_S = 600.0


@dataclass
class StationSpec:
    """The hardware path's watchdogs: how long each process waits for the other."""

    #: With no valid command for longer than this (s), the station makes a protective stop
    #: (hardware/actuation.py).
    command_timeout: float = 0.01
    #: With no status for longer than this (s), the controller stops commanding (real time).
    status_timeout: float = 0.05
    #: How long (s of wall time) either side waits for the other's answer in lockstep before
    #: it gives up (a lost controller: the station's protective stop).
    lockstep_timeout: float = 10.0
    #: How long (s of wall time) each waits for the other's first message (the controller's
    #: start, its compilation included).
    start_timeout: float = 60.0


def check_station(s: StationSpec, check: RangeCheck) -> None:
    for key in ("command_timeout", "status_timeout", "lockstep_timeout", "start_timeout"):
        value = getattr(s, key)
        check.positive(f"station.{key}", value)
        if value > MAX_WAIT_S:
            check.fail(f"station.{key}", f"must be <= {MAX_WAIT_S:g} s, got {value}")
