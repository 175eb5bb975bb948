"""`lwa4-sim run SCENARIO --over-lcm`: the station and the controller as two processes on
the run's own LCM channels (a unique suffix; with `netns`, in a network namespace of their
own), then the usual run folder from their logs, with the message traffic (traffic.csv)
and the timing (timing.json; its percentiles in metrics.json, real time only).

The series is the in-process one's (simulation/simulate.collect): the station's state,
torque, person and true distances, the controller's logs at the same ticks (a tick it did
not answer repeats its last answer); a run the station stopped has status "stopped" and
the cause, and metrics.json's "station" says how the arm came to rest.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import tempfile
import uuid
from collections.abc import Callable
from pathlib import Path

import numpy as np

from lwa4_drake.common.atomic import write_text_atomically
from lwa4_drake.common.errors import ScenarioError, one_line
from lwa4_drake.hardware.bus import DEFAULT_URL, utime
from lwa4_drake.hardware.logfile import load_log
from lwa4_drake.hardware.netns import Namespace
from lwa4_drake.hardware.station import check_over_lcm, tick_times
from lwa4_drake.hardware.timing import timing_figure, timing_summary
from lwa4_drake.results.run_folder import FIGURES_FOLDER, run_to_folder, write_json
from lwa4_drake.robot.limits import joint_limits
from lwa4_drake.simulation.diagram import build_diagram
from lwa4_drake.simulation.scenario import Scenario, scenario_yaml
from lwa4_drake.simulation.simulate import collect
from lwa4_drake.simulation.timeseries import TimeSeries

TRAFFIC_FILE = "traffic.csv"
TIMING_FILE = "timing.json"
#: Speeds below this count as at rest (rad/s).
REST_SPEED = 1e-3
#: Real time: the two processes' SCHED_FIFO priority, where permitted (1-99; below the
#: kernel's threaded interrupts, at 50). At the default policy the controller was
#: preempted: 2-3 ms of wall time in a tick of 0.8-1.2 ms of its own CPU time, measured at
#: 200 Hz. The kernel caps real-time tasks at sched_rt_runtime_us (95 % of each second):
#: a controller that needs more is stopped for the rest of the second (50 ms, measured).
REAL_TIME_PRIORITY = 49
#: What a process's stderr holds when it ended on an uncaught exception (exit status 1,
#: as a run that failed; its last line is the error).
TRACEBACK = "Traceback (most recent call last)"
#: How long after the station ends the controller may take to end (s).
END_GRACE_S = 10.0


def process_command(verb: str, scenario_file: Path, suffix: str, lockstep: bool,
                    log_file: Path, url: str = DEFAULT_URL) -> list[str]:
    """The command line of `lwa4-sim station` or `lwa4-sim control`."""
    return [sys.executable, "-m", "lwa4_drake.cli", verb, str(scenario_file), "--suffix", suffix,
            "--url", url, "--log", str(log_file), *(["--lockstep"] if lockstep else [])]


def real_time_setup(core: int) -> Callable[[], None]:
    """A real-time child's setup before it runs: pinned to `core`, and at SCHED_FIFO
    priority REAL_TIME_PRIORITY where the system permits it (root, CAP_SYS_NICE), as a
    robot's control loop runs; else at the default policy (scheduling_policy says which)."""
    def setup() -> None:
        os.sched_setaffinity(0, {core})
        with contextlib.suppress(OSError):
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(REAL_TIME_PRIORITY))
    return setup


def scheduling_policy(pid: int) -> str:
    """A running process's scheduling policy, by name."""
    try:
        policy = os.sched_getscheduler(pid)
    except OSError:
        return "unknown"
    return {os.SCHED_FIFO: "SCHED_FIFO", os.SCHED_RR: "SCHED_RR"}.get(policy, "SCHED_OTHER")


def run_pair(scenario: Scenario, work: Path, lockstep: bool, netns: bool | Namespace
             ) -> tuple[Path, Path, str, dict[str, str]]:
    """Run the two processes to their end (in a namespace of their own with `netns`, or in
    the one given, which other runs may share); their log files, the error lines of a
    process that failed (a Python traceback's last line too) and their scheduling
    policies."""
    scenario_file = work / "scenario.yaml"
    scenario_file.write_text(scenario_yaml(scenario), encoding="utf-8")
    suffix = f"_{os.getpid()}_{uuid.uuid4().hex[:8]}"
    logs = work / "station.npz", work / "controller.npz"
    namespace = netns if isinstance(netns, Namespace) else Namespace() if netns else None
    wrap = namespace.command if namespace else list
    cores = sorted(os.sched_getaffinity(0))
    pinned = [None, None] if lockstep or len(cores) < 2 else [
        real_time_setup(cores[0]), real_time_setup(cores[1])]
    try:
        station = subprocess.Popen(wrap(process_command("station", scenario_file, suffix,
                                                         lockstep, logs[0])),
                                   stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                   preexec_fn=pinned[0])
        controller = subprocess.Popen(wrap(process_command("control", scenario_file, suffix,
                                                            lockstep, logs[1])),
                                      stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                      preexec_fn=pinned[1])
        policies = {"station": scheduling_policy(station.pid),
                    "controller": scheduling_policy(controller.pid)}
        _, station_error = station.communicate()
        try:
            _, controller_error = controller.communicate(timeout=END_GRACE_S)
        except subprocess.TimeoutExpired:
            controller.kill()
            _, controller_error = controller.communicate()
    finally:
        if namespace and namespace is not netns:
            namespace.close()
    return logs[0], logs[1], error_lines([("station", station.returncode, station_error), (
        "controller", controller.returncode, controller_error)]), policies


def error_lines(ended: list[tuple[str, int, bytes]]) -> str:
    """The last stderr line of each (name, exit status, stderr) process that failed: ended
    on an uncaught exception, or with a status other than 0 and 1 (a signal: its exit
    status, when it wrote nothing)."""
    errors = []
    for name, status, raw in ended:
        text = raw.decode(errors="replace")
        if status not in (0, 1) or TRACEBACK in text:
            lines = text.strip().splitlines()
            errors.append(f"{name}: {lines[-1] if lines else f'exit status {status}'}")
    return "; ".join(errors)


#: What the station logs, and the series takes from it: the truth.
STATION_LOGS = ("state", "torque", "person", "truth")


def series_of(scenario: Scenario, station: dict, controller: dict, gain: float) -> TimeSeries:
    """The run's TimeSeries: the station's samples with the controller's rows of the same
    ticks. A tick the controller did not answer (real time: skipped; a controller lost)
    repeats its last answer's row: the command the station held."""
    _, handles = build_diagram(scenario)
    period = scenario.control.period
    ticks = np.rint(controller["t"] / period).astype(int)
    rows = np.searchsorted(ticks, np.rint(station["t"] / period).astype(int), side="right") - 1
    data = {key: station[key] for key in STATION_LOGS if key in station}
    for key in handles.loggers.keys() - data.keys():
        size = handles.loggers[key].get_input_port().size()
        data[key] = controller[key][np.maximum(rows, 0)] if ticks.size else \
            np.full((len(rows), size), np.nan)
    return collect(handles, station["t"], data, gain)


def stop_metrics(scenario: Scenario, station: dict, stop_time: float | None) -> dict:
    """After the protective stop: the fastest joint against its limit, at the stop and at
    any time after it; when the arm came to rest (s after the stop; None if it did not)."""
    if stop_time is None:
        return {}
    after = station["t"] >= stop_time
    speeds = np.abs(station["state"][after, scenario.q0.size:])
    if speeds.size == 0:
        return {}
    ratios = np.max(speeds / joint_limits(scenario.arm.plant).velocity, axis=1)
    moving = np.flatnonzero(np.max(speeds, axis=1) >= REST_SPEED)
    rest = 0.0 if moving.size == 0 else None if moving[-1] == ratios.size - 1 else \
        float(station["t"][after][moving[-1] + 1] - stop_time)
    return {"stop_speed_ratio_at_stop": float(ratios[0]),
            "stop_max_speed_ratio": float(ratios.max()), "stop_rest_after_s": rest}


def traffic_csv(scenario: Scenario, station: dict, facts: dict) -> str:
    """The station's messages: each status sent (its first sending) and each command
    received, with its verdict (ok, or why it was refused)."""
    lines = ["wall_s,channel,utime,verdict"]
    for w, t in zip(station["sent"], tick_times(scenario), strict=False):
        lines.append(f"{w:.6f},STATUS,{utime(t)},sent")
    for (w, u), verdict in zip(station["traffic"], facts["verdicts"], strict=True):
        lines.append(f"{w:.6f},COMMAND,{int(u)},{verdict}")
    return "\n".join(lines) + "\n"


def lcm_run(lockstep: bool, netns: bool | Namespace):
    """The run_to_folder `run` of the hardware path."""

    def run(scenario: Scenario, folder: Path) -> tuple[TimeSeries, dict]:
        with tempfile.TemporaryDirectory(prefix="lwa4_lcm_") as work:
            station_file, controller_file, error, policies = run_pair(
                scenario, Path(work), lockstep, netns)
            if not station_file.exists():
                raise ScenarioError(f"the station did not run: {error}")
            # the controller may have been killed or have failed: its log may be missing
            station, station_facts = load_log(station_file)
            controller, controller_facts = load_log(controller_file) \
                if controller_file.exists() else ({"t": np.zeros(0)}, {"gain": 0.0,
                                                    "status": "lost", "message": "no log"})
        series = series_of(scenario, station, controller, controller_facts["gain"])
        stop = station_facts["stop_time"]
        if stop is not None:
            series.status, series.message = "stopped", one_line(
                f"protective stop at t = {stop:.4f} s: {station_facts['stop_cause']}")
        elif controller_facts["status"] != "ok":
            series.status, series.message = "failed", controller_facts["message"]
        write_text_atomically(folder / TRAFFIC_FILE, traffic_csv(scenario, station, station_facts))
        timing = timing_summary(station, controller, lockstep)
        write_json(folder / TIMING_FILE, timing)
        if not lockstep and len(controller["t"]):
            timing_figure(station, controller, folder / FIGURES_FOLDER / "timing.png")
        station_metrics = {"mode": "lockstep" if lockstep else "real time",
                           "netns": bool(netns), "scheduling": policies,
                           "protective_stop": stop is not None,
                           "stop_time_s": stop, "stop_cause": station_facts["stop_cause"],
                           "refused_commands": station_facts["refused"],
                           "controller_status": controller_facts["status"],
                           "controller_message": controller_facts["message"],
                           **stop_metrics(scenario, station, stop)}
        return series, {"station": station_metrics,
                        **({} if lockstep else {"timing": timing})}

    return run


def run_over_lcm(scenario: Scenario, out: Path, lockstep: bool = False,
                 netns: bool | Namespace = False,
                 replay: bool = True, figures: bool = True, force: bool = False) -> dict:
    """The scenario over LCM into the run folder `out`; returns its metrics. `netns`: in a
    network namespace of the run's own (True) or in the one given. What the hardware path
    does not run is refused before anything starts (ScenarioError)."""
    check_over_lcm(scenario)
    return run_to_folder(scenario, out, replay=replay, figures=figures, force=force,
                         run=lcm_run(lockstep, netns))
