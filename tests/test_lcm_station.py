"""The hardware path: the station and the controller as two processes on LCM,
each run inside a network namespace of its own (hardware/netns.py), so no LCM traffic
reaches the machine's network; where none can be made, the tests skip and say why."""

from __future__ import annotations

import gc
import subprocess
import sys
import threading
import weakref

import numpy as np
import pytest

from lwa4_drake.hardware.collector import collector_paused
from lwa4_drake.hardware.logfile import load_log
from lwa4_drake.hardware.netns import Namespace, namespace_unavailable
from lwa4_drake.hardware.over_lcm import process_command, run_over_lcm
from lwa4_drake.results.run_folder import load_metrics, load_series
from lwa4_drake.simulation.scenario import load_scenario, scenario_yaml
from lwa4_drake.simulation.simulate import simulate
from lwa4_drake.studies.campaign.faults import level_overrides

WHY = namespace_unavailable()
pytestmark = pytest.mark.skipif(WHY is not None, reason=f"no network namespace: {WHY}")
FIELDS = ("q", "qdot", "torque", "tip_position", "distances", "safety", "path", "person_pose")
PERCEIVED_FIELDS = ("perception", "perception_margin", "perceived_distances")


@pytest.mark.parametrize("name, overrides", [
    ("benchmark", ["duration=0.4"]),
    ("serve_lean", ["duration=0.3", "trajectory.allowed_delay=0.1"]),  # filter, person, path
    ("serve_lean", ["duration=0.3", "trajectory.allowed_delay=0.1",
                    "model_error.control_delay=1"]),  # a real arm's bus: a cycle late
    # the cameras' frames on the bus, the tracker and the observers in the controller, the
    # arm as it really is in the station (the fault campaigns' default+identified)
    ("serve_lean", ["duration=0.5", "trajectory.allowed_delay=0.1",
                    "model_error.control_delay=1", *level_overrides("default+identified")]),
    # a frame that arrives as it is captured, lost frames; encoders, torque noise, masses
    ("serve_raise_hand", ["duration=0.3", "trajectory.allowed_delay=0.1",
                          "perception.enabled=true", "perception.latency=0.0",
                          "perception.dropout=0.3", "model_error.encoder_resolution=1.0e-4",
                          "model_error.torque_noise=0.2", "model_error.mass_scale=1.1",
                          "control.disturbance_observer=0.005"]),
])
def test_lockstep_over_lcm_is_the_in_process_run_bit_for_bit(tmp_path, name, overrides):
    """Every logged array equal, not close: the doubles travel unchanged in lcmt_iiwa_status
    and lcmt_scope, the command of t_k is applied over [t_k+d, t_k+d+1) as the in-process
    delay and hold apply it, the frames that arrive at t_k reach the controller's tracker
    at t_k, and the controller's discrete update runs at the tick's inputs, as the
    simulator's."""
    scenario = load_scenario(name, overrides)
    metrics = run_over_lcm(scenario, tmp_path / "run", lockstep=True, netns=True,
                           replay=False, figures=False)
    assert metrics["status"] == "ok", metrics.get("message")
    assert metrics["station"]["refused_commands"] == {}
    over, inside = load_series(tmp_path / "run"), simulate(scenario)
    assert np.array_equal(over.t, inside.t)
    for field in FIELDS + (PERCEIVED_FIELDS if scenario.perception.enabled else ()):
        assert np.array_equal(getattr(over, field), getattr(inside, field), equal_nan=True), \
            field
    # a command a status; a status LCM lost is sent again, and answered again
    assert (tmp_path / "run" / "traffic.csv").read_text().count("COMMAND") >= len(over.t)


#: A controller that SIGKILLs itself when it waits for its (KILL_AT_TICK + 1)-th status:
#: killed mid-run at a known tick, whatever the machine's load (a wall-clock timer may fire
#: before a busy controller has sent its first command). It imports the package as
#: `python -m` does, from the working directory first: the copy whose compiled kernels the
#: suite has cached (an installed copy's would compile cold, past the station's start).
DYING_CONTROLLER = """
import os, runpy, signal, sys
sys.path[0] = os.getcwd()
from lwa4_drake.hardware import bus
wait, waits = bus.Bus.wait_until, [0]
def wait_until(self, *args, **kwargs):
    waits[0] += 1
    if waits[0] > {ticks}:
        os.kill(os.getpid(), signal.SIGKILL)
    return wait(self, *args, **kwargs)
bus.Bus.wait_until = wait_until
sys.argv[0] = "lwa4_drake.cli"
runpy.run_module("lwa4_drake.cli", run_name="__main__")
"""
KILL_AT_TICK = 3000  # t = 3 s at the 1 ms period
#: The benchmark within the URDF's limits: the filter with hard limits on a scaled path.
WITHIN_LIMITS = ("safety.enabled=true", "safety.joint_limits=true", "trajectory.time_scaling=true")


def test_killed_controller_makes_the_station_stop_within_its_limits(tmp_path, monkeypatch):
    scenario = load_scenario("benchmark", ["duration=10.0", "station.lockstep_timeout=0.5",
                                           *WITHIN_LIMITS])
    launcher = tmp_path / "dying_controller.py"
    launcher.write_text(DYING_CONTROLLER.format(ticks=KILL_AT_TICK))

    def command(verb, *args, **kwargs):
        line = process_command(verb, *args, **kwargs)
        return [line[0], str(launcher), *line[3:]] if verb == "control" else line

    monkeypatch.setattr("lwa4_drake.hardware.over_lcm.process_command", command)
    metrics = run_over_lcm(scenario, tmp_path / "run", lockstep=True, netns=True,
                           replay=False, figures=False)
    assert "station" in metrics, metrics.get("message")
    station = metrics["station"]
    assert metrics["status"] == "stopped" and "protective stop" in metrics["message"]
    # the last command answered the status of t = 2.999 s: the station stops within the
    # command timeout of it
    kill_time = KILL_AT_TICK * scenario.control.period
    assert kill_time - 2 * scenario.control.period <= station["stop_time_s"] \
        <= kill_time + scenario.station.command_timeout + scenario.control.period
    # no joint beyond its URDF speed, at the stop or after it (the filter's hard limits held
    # the arm within them up to the stop: the 1 % a speed may pass by, as everywhere)
    assert station["stop_max_speed_ratio"] <= 1.01
    assert station["stop_max_speed_ratio"] <= max(1.0, station["stop_speed_ratio_at_stop"])
    assert station["stop_rest_after_s"] is not None and station["stop_rest_after_s"] <= 0.5
    assert load_metrics(tmp_path / "run")["station"]["stop_cause"]


def test_in_real_time_the_watchdog_stops_the_arm_a_timeout_after_the_command_due(
        tmp_path, monkeypatch):
    """Real time, a one-period bus (d = 1) at 200 Hz: the controller dies mid-run; the
    station stops at the first tick whose due command (that of t_k - d) the newest one lags
    by more than command_timeout, t = last + (d + 1)·period + timeout, and the arm comes to
    rest within its limits. Until then the last torque is held open loop: at the default
    10 ms the fastest joint is at 0.52 of its limit at the stop; at 50 ms it was at 1.15
    (measured), so the timeout is part of the safety claim."""
    scenario = load_scenario("benchmark", [
        "duration=2.0", "control.period=0.005", "log_period=0.005",
        "model_error.control_delay=1", *WITHIN_LIMITS])
    launcher = tmp_path / "dying_controller.py"
    launcher.write_text(DYING_CONTROLLER.format(ticks=100))

    def command(verb, *args, **kwargs):
        line = process_command(verb, *args, **kwargs)
        return [line[0], str(launcher), *line[3:]] if verb == "control" else line

    monkeypatch.setattr("lwa4_drake.hardware.over_lcm.process_command", command)
    metrics = run_over_lcm(scenario, tmp_path / "run", netns=True, replay=False,
                           figures=False)
    station, period = metrics["station"], scenario.control.period
    assert metrics["status"] == "stopped" and "no command for" in station["stop_cause"]
    commands = [line.split(",") for line in (tmp_path / "run" / "traffic.csv").read_text()
                .splitlines()[1:] if ",COMMAND," in line and line.endswith(",ok")]
    last = max(int(utime) for _, _, utime, _ in commands) * 1e-6
    assert last >= 0.45  # it answered up to its death, at its 101st wait
    assert station["stop_time_s"] == pytest.approx(
        last + 2 * period + scenario.station.command_timeout, abs=1e-6)
    assert station["stop_max_speed_ratio"] <= 1.01
    assert station["stop_rest_after_s"] is not None and station["stop_rest_after_s"] <= 0.5


def test_without_a_multicast_route_the_station_says_so_in_one_line(tmp_path):
    scenario_file = tmp_path / "scenario.yaml"
    scenario_file.write_text(scenario_yaml(load_scenario("benchmark", ["duration=0.01"])))
    with Namespace(route=False) as ns:
        done = subprocess.run(ns.command(process_command(
            "station", scenario_file, "_noroute", True, tmp_path / "s.npz")),
            capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "ip route add 224.0.0.0/4 dev lo" in lines[0], done.stderr


def test_two_lockstep_pairs_on_one_network_do_not_cross_talk(tmp_path):
    """Two runs at once in one namespace (one multicast group and port): each pair keeps to
    its channel suffix, so each reproduces its own in-process run bit for bit."""
    scenarios = [load_scenario("benchmark", ["duration=0.3", f"avoidance.escape_velocity={v}"])
                 for v in (5, 20)]
    results = {}
    with Namespace() as ns:
        runs = [threading.Thread(target=lambda i=i: results.update({i: run_over_lcm(
            scenarios[i], tmp_path / f"run{i}", lockstep=True, netns=ns, replay=False,
            figures=False)})) for i in range(2)]
        for run in runs:
            run.start()
        for run in runs:
            run.join()
    for i, scenario in enumerate(scenarios):
        assert results[i]["status"] == "ok", results[i].get("message")
        assert results[i]["station"]["refused_commands"] == {}
        assert np.array_equal(load_series(tmp_path / f"run{i}").q, simulate(scenario).q)
    assert not np.array_equal(load_series(tmp_path / "run0").q, load_series(tmp_path / "run1").q)


BAD_CONTROLLER = """
import math, sys, time
from drake import lcmt_iiwa_command, lcmt_iiwa_status
from lwa4_drake.hardware.bus import COMMAND_CHANNEL, STATUS_CHANNEL, Bus
link = Bus(sys.argv[1], sys.argv[2])
heard = []
link[STATUS_CHANNEL].Subscribe(STATUS_CHANNEL,
                               lambda data: heard.append(lcmt_iiwa_status.decode(data).utime))
def send(utime, torque):
    c = lcmt_iiwa_command()
    c.utime, c.num_joints, c.joint_position = utime, 7, [0.0] * 7
    c.num_torques, c.joint_torque = len(torque), torque
    link[COMMAND_CHANNEL].Publish(COMMAND_CHANNEL, c.encode())
    time.sleep(0.002)  # LCM drops some messages sent back to back (hardware/bus.py)
bad = [[0.0] * 6, [math.nan] + [0.0] * 6, [1000.0] + [0.0] * 6]
spoilt = set()
while link.wait_until([STATUS_CHANNEL], lambda: bool(heard), 5.0):
    for utime in sorted(set(heard)):  # every status heard, repeats too, gets its answer
        if bad and utime not in spoilt:
            send(utime, bad.pop(0))
            spoilt.add(utime)
        send(utime, [0.1] * 7)
    heard.clear()
"""


def test_station_refuses_and_counts_bad_commands_and_never_applies_them(tmp_path):
    scenario_file = tmp_path / "scenario.yaml"
    scenario_file.write_text(scenario_yaml(load_scenario("benchmark", ["duration=0.01"])))
    with Namespace() as ns:
        url = "udpm://239.255.76.67:7667?ttl=0"
        station = subprocess.Popen(ns.command(process_command(
            "station", scenario_file, "_bad", True, tmp_path / "s.npz")),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        bad = subprocess.Popen(ns.command([sys.executable, "-c", BAD_CONTROLLER, url, "_bad"]))
        out, err = station.communicate(timeout=120)
        bad.wait(timeout=30)
    assert station.returncode == 0, err
    arrays, facts = load_log(tmp_path / "s.npz")
    assert facts["refused"] == {"joint_count": 1, "not_finite": 1, "beyond_effort": 1}, (
        facts, arrays["traffic"])
    assert facts["stop_time"] is None
    assert np.all(arrays["torque"][1:] == 0.1)  # only the valid commands were applied


FADING_STATION = """
import sys
from drake import lcmt_iiwa_command, lcmt_iiwa_status
from lwa4_drake.hardware.bus import COMMAND_CHANNEL, STATUS_CHANNEL, Bus
link = Bus(sys.argv[1], sys.argv[2])
answers = []
link[COMMAND_CHANNEL].Subscribe(COMMAND_CHANNEL,
                                lambda data: answers.append(lcmt_iiwa_command.decode(data).utime))
for k in range(3):  # three statuses, each until it is answered; then silence
    s = lcmt_iiwa_status()
    s.utime, s.num_joints = k * 1000, 7
    for name in ("joint_position_measured", "joint_velocity_estimated",
                 "joint_position_commanded", "joint_position_ipo", "joint_torque_measured",
                 "joint_torque_commanded", "joint_torque_external"):
        setattr(s, name, [0.0] * 7)
    while not link.wait_until([COMMAND_CHANNEL], lambda: k * 1000 in answers, 0.05):
        link[STATUS_CHANNEL].Publish(STATUS_CHANNEL, s.encode())
"""


def test_controller_stops_commanding_when_the_status_goes_stale(tmp_path):
    scenario_file = tmp_path / "scenario.yaml"
    scenario_file.write_text(scenario_yaml(load_scenario(
        "benchmark", ["duration=1.0", "station.status_timeout=0.2"])))
    with Namespace() as ns:
        url = "udpm://239.255.76.67:7667?ttl=0"
        controller = subprocess.Popen(ns.command(process_command(
            "control", scenario_file, "_stale", False, tmp_path / "c.npz")),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        subprocess.run(ns.command([sys.executable, "-c", FADING_STATION, url, "_stale"]),
                       check=True, timeout=60)
        out, err = controller.communicate(timeout=120)
    assert controller.returncode == 1, err
    arrays, facts = load_log(tmp_path / "c.npz")
    assert facts["status"] == "stale" and "stopped commanding" in facts["message"]
    assert len(arrays["t"]) == 3  # one command a status, none after the last


@pytest.mark.parametrize("delay", [0, 1])
def test_real_time_run_reports_its_timing(tmp_path, delay):
    """At 200 Hz on the wall clock: the usual folder, timing.json, the percentiles in
    metrics.json and the histogram; with a one-period delay the last tick's answer is never
    due, so one tick fewer is judged. Deadlines are reported, not asserted: CI machines are
    shared (docs/guide/hardware.md has the numbers measured here)."""
    scenario = load_scenario("benchmark", ["duration=0.5", "control.period=0.005",
                                           "log_period=0.005", "station.command_timeout=0.05",
                                           f"model_error.control_delay={delay}"])
    metrics = run_over_lcm(scenario, tmp_path / "run", netns=True, replay=False)
    timing = metrics["timing"]
    assert metrics["station"]["mode"] == "real time"
    assert metrics["station"]["scheduling"]["controller"] in ("SCHED_FIFO", "SCHED_OTHER")
    assert timing["ticks"] == 100 - delay and isinstance(timing["missed_deadlines"], int)
    assert timing["compute"]["count"] >= 50 and 0 < timing["compute"]["p50_ms"] < 5.0
    assert 0 < timing["round_trip"]["p50_ms"] < 5.0
    assert (tmp_path / "run" / "timing.json").exists()
    assert (tmp_path / "run" / "figures" / "timing.png").exists()


def test_no_collection_runs_inside_the_loop_and_the_collector_comes_back():
    """Within the loop's block the collector is off and what setup built is frozen (no
    collection would scan it); cycles made there wait, and are collected after."""

    class Node:
        def __init__(self) -> None:
            self.me = self

    collections = []

    def count(phase, info):
        if phase == "stop":
            collections.append(info["generation"])

    gc.callbacks.append(count)
    try:
        with collector_paused():
            assert not gc.isenabled() and gc.get_freeze_count() > 0
            start = len(collections)
            kept = [weakref.ref(Node()) for _ in range(100_000)]  # far past gen 0's threshold
            assert len(collections) == start and all(ref() is not None for ref in kept)
        assert gc.isenabled() and gc.get_freeze_count() == 0
        gc.collect()
        assert all(ref() is None for ref in kept)
    finally:
        gc.callbacks.remove(count)
