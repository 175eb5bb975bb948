"""The simulated LWA4 station (`lwa4-sim station`): the plant as it really is (the
model_error section's payload, masses, friction and torque noise; the encoders' resolution
in the status), the scene and the person, publishing the arm's status (Drake's
lcmt_iiwa_status: 7 joints' positions, velocities, the torques applied) every control period
and applying the torque commands it receives. The person goes on the bus as a sensor would
see him: without perception, his skeleton every period (lcmt_scope: [θ, θ̇, θ̈], what an
ideal skeleton tracker would publish); with it, each camera's frames (perception/camera.py,
lcmt_scope: its `frames` vector) at the tick they arrive, the camera's rate and latency, as a
camera driver publishes them. The controller tracks them.

The command answering t_k is applied over [t_k+d, t_k+d+1), d = model_error.control_delay
periods (the in-process DiscreteTimeDelay before the hold; no torque before the first).
The loop is driven by hand (SPEC §12): AdvanceTo(t_k) (at t_0 the context Initialize left,
before the tick's updates, as the in-process logs see it), a forced publish, then the bus
is handled until the command that answers t_k (its utime within ±1 µs) or a deadline:
  lockstep   the deadline is station.lockstep_timeout of wall time: deterministic, the
             in-process run bit for bit;
  real time  the status goes out on its tick of the wall clock, as a real arm's would,
             the plant's next period simulated beforehand. With d = 0 the command's
             deadline is t_k + period less the station's own step, reserved at its recent
             largest (STEP_RESERVE_DECAY), since the period is simulated with it; with
             d >= 1 (a real arm's bus: the command takes effect on a later cycle) it is
             the tick it is applied at, d whole periods, the station's step running beside
             the controller's. A late command is applied from the next tick.
The watchdog: with no valid command for longer than station.command_timeout (of simulated
time; in lockstep, a controller that does not answer within lockstep_timeout), the station
makes a protective stop (hardware/actuation.py), latched for the rest of the run and
reported. A malformed or out-of-range command (hardware/messages.py) is refused, counted and
never applied.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from drake import lcmt_iiwa_status, lcmt_scope
from pydrake.manipulation import IiwaStatusSender
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort, TriggerType
from pydrake.systems.lcm import LcmPublisherSystem, LcmScopeSystem
from pydrake.systems.primitives import Demultiplexer

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.hardware.actuation import StationActuation
from lwa4_drake.hardware.bus import (
    CAMERA_CHANNELS,
    COMMAND_CHANNEL,
    SKELETON_CHANNEL,
    STATUS_CHANNEL,
    Bus,
    BusError,
    utime,
)
from lwa4_drake.hardware.collector import collector_paused
from lwa4_drake.hardware.logfile import save_log
from lwa4_drake.hardware.messages import Command, read_command
from lwa4_drake.robot.limits import joint_limits
from lwa4_drake.perception.camera import has_arrival
from lwa4_drake.simulation.diagram import (
    add_true_distances,
    log_ports,
    logs_true_distances,
    scene_model,
)
from lwa4_drake.simulation.model_error import (
    add_joint_disturbances,
    measured_state,
    set_plant_errors,
)
from lwa4_drake.simulation.perceived_scene import add_cameras
from lwa4_drake.simulation.scenario import ControllerKind, Scenario
from lwa4_drake.simulation.scene import add_scene
from lwa4_drake.simulation.stepping import simulator_config

#: While waiting for a command in lockstep, the status is sent again this often (s): a
#: controller that subscribes late still hears the first, and a status or command that LCM
#: lost (it drops some messages sent back to back, measured) is sent again.
RESEND_S = 0.02
#: Real time: the wall time reserved for the station's own step is its largest of late,
#: forgetting 1 % a tick (a spike, a collection's pause, is not reserved for the whole run).
STEP_RESERVE_DECAY = 0.99


def check_over_lcm(scenario: Scenario) -> None:
    """What the hardware path does not run, refused in one line."""
    if scenario.controller != ControllerKind.TASK_SPACE.value:
        raise ScenarioError("controller: only task_space runs over LCM")
    ratio = scenario.log_period / scenario.control.period
    if abs(ratio - round(ratio)) > 1e-9:
        raise ScenarioError(f"log_period: must be a multiple of control.period over LCM "
                            f"(the controller logs at its ticks), got {scenario.log_period}")


def tick_times(scenario: Scenario) -> np.ndarray:
    """The control ticks t_k = k·period up to the run's end (its end included when on a
    tick): a status each, and a command answering each."""
    period = scenario.control.period
    count = math.floor(scenario.run_duration / period + 1e-9)
    return np.arange(count + 1) * period


@dataclass
class StationLog:
    """What the station recorded: its loggers' samples, the watchdog, the traffic."""

    t: np.ndarray
    state: np.ndarray
    torque: np.ndarray
    person: np.ndarray
    truth: np.ndarray | None = None  # the true distances' objective, where it is logged
    stop_time: float | None = None  # when the protective stop began (s)
    stop_cause: str = ""
    refused: Counter = field(default_factory=Counter)
    #: per tick: wall time the status went (s from start), the round trip to its answer
    #: (s, NaN: none); whether the answer missed its deadline (the last control_delay
    #: ticks, whose answers are never due, left out)
    sent: list[float] = field(default_factory=list)
    round_trip: list[float] = field(default_factory=list)
    missed: list[bool] = field(default_factory=list)
    #: every command received: wall time (s from start), utime, verdict ("ok" or why refused)
    traffic: list[tuple[float, int, str]] = field(default_factory=list)


def build_station(scenario: Scenario, link: Bus) -> tuple[Diagram, dict]:
    """The station's diagram: the scene with the plant's errors (friction, torque noise;
    the payload and masses are set on its context, set_plant_errors), its actuation (command
    or protective stop, the exported inputs "command" and "stop"), the status (the encoders'
    positions), the skeleton's or, with perception, the cameras' publishers, the true
    distances where the control's are not, and the loggers; and its systems by name."""
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    plant, model = scene.plant, scene.model
    n = plant.num_velocities()
    state = plant.get_state_output_port(model)
    add_joint_disturbances(builder, plant, state, scenario)
    actuation = builder.AddNamedSystem("station_actuation", StationActuation(plant))
    builder.Connect(state, actuation.state_port)
    torque = actuation.get_output_port()
    builder.Connect(torque, plant.get_actuation_input_port(model))
    builder.ExportInput(actuation.command_port, "command")
    builder.ExportInput(actuation.stop_port, "stop")
    split = builder.AddNamedSystem("state_split", Demultiplexer([n, n]))
    builder.Connect(measured_state(builder, state, n, scenario), split.get_input_port())
    sender = builder.AddNamedSystem("status_sender", IiwaStatusSender(n))
    for name, port in (("position_commanded", split.get_output_port(0)),
                       ("position_measured", split.get_output_port(0)),
                       ("velocity_estimated", split.get_output_port(1)),
                       ("torque_commanded", torque), ("torque_measured", torque)):
        builder.Connect(port, sender.GetInputPort(name))
    publishers = {"status": scope_publisher(builder, link, STATUS_CHANNEL,
                                            sender.get_output_port(), lcmt_iiwa_status)}
    logged = {"state": state, "torque": torque}
    if scenario.perception.enabled or logs_true_distances(scenario):
        table, chain, _, _ = scene_model(scenario, scene)
    cameras = {}
    if scenario.perception.enabled:  # the cameras' frames, not the skeleton
        for name, frames in add_cameras(builder, scenario, table, scene.person).items():
            publishers[name] = scope_publisher(builder, link, CAMERA_CHANNELS[name], frames)
            cameras[name] = frames
    elif scene.person is not None:
        publishers["skeleton"] = scope_publisher(builder, link, SKELETON_CHANNEL,
                                                 scene.person.GetOutputPort("skeleton"))
    if scene.person is not None:
        logged["person"] = scene.person.GetOutputPort("pose")
    if logs_true_distances(scenario):
        logged["truth"] = add_true_distances(builder, scenario, scene, table, chain,
                                             state).GetOutputPort("objective")
    loggers = log_ports(builder, logged, scenario.log_period)
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}_station")
    return diagram, {"plant": plant, "model": model, "publishers": publishers,
                     "cameras": cameras, "loggers": loggers}


def scope_publisher(builder: DiagramBuilder, link: Bus, channel: str, port: OutputPort,
                    message_type=None) -> LcmPublisherSystem:
    """A publisher of `port` on `channel` when forced: its message (`message_type`), or the
    vector as an lcmt_scope (utime: the context's time)."""
    if message_type is None:
        scope = builder.AddNamedSystem(f"{channel.lower()}_scope", LcmScopeSystem(port.size()))
        builder.Connect(port, scope.get_input_port())
        port, message_type = scope.get_output_port(), lcmt_scope
    publisher = builder.AddNamedSystem(f"{channel.lower()}_publisher", LcmPublisherSystem.Make(
        channel, message_type, link[channel], use_cpp_serializer=True,
        publish_triggers={TriggerType.kForced}))
    builder.Connect(port, publisher.get_input_port())
    return publisher


def run_station(scenario: Scenario, link: Bus, lockstep: bool) -> StationLog:
    """Run the station for the scenario's duration against a controller on `link`."""
    check_over_lcm(scenario)
    diagram, systems = build_station(scenario, link)
    plant = systems["plant"]
    effort = joint_limits(plant).effort
    simulator = Simulator(diagram)
    ApplySimulatorConfig(simulator_config(scenario), simulator)
    root = simulator.get_mutable_context()
    plant_context = plant.GetMyContextFromRoot(root)
    plant.SetPositions(plant_context, scenario.q0)
    set_plant_errors(plant, plant_context, systems["model"], scenario)
    command_port, stop_port = diagram.GetInputPort("command"), diagram.GetInputPort("stop")
    command_port.FixValue(root, np.zeros(len(effort)))
    stop_port.FixValue(root, [0.0])
    simulator.Initialize()
    log = StationLog(np.zeros(0), np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)))
    pending: list[Command] = []  # accepted, not yet applied nor passed over
    arrival: dict[int, float] = {}  # each accepted command's first arrival, by utime
    newest = [0]  # the newest accepted command's utime
    start = time.perf_counter()

    def receive(data: bytes) -> None:
        command = read_command(data, effort)
        now = time.perf_counter()
        log.traffic.append((now, command.utime, command.refusal or "ok"))
        if command.torque is None:
            log.refused[command.refusal] += 1
        else:
            arrival.setdefault(command.utime, now)
            pending.append(command)
            newest[0] = max(newest[0], command.utime)

    def answered(t: float) -> bool:
        return first_arrival(arrival, t) is not None

    commands = [COMMAND_CHANNEL]
    link[COMMAND_CHANNEL].Subscribe(COMMAND_CHANNEL, receive)
    # the skeleton or the frames before the status: the controller answers the status, them
    # in hand; a camera's frames only on a frame's arrival (in lockstep every tick, so that
    # the controller knows when none comes)
    cameras = systems["cameras"]
    publish = [(p, p.GetMyContextFromRoot(root), cameras.get(name)) for name, p in sorted(
        systems["publishers"].items(), key=lambda item: item[0] == "status")]

    def publish_tick() -> None:
        for system, context, frames in publish:
            if frames is None or lockstep or has_arrival(frames.Eval(
                    frames.get_system().GetMyContextFromRoot(root))):
                system.ForcedPublish(context)

    spec, period = scenario.station, scenario.control.period
    delay = scenario.model_error.control_delay
    applied, lost = -1, False  # the utime of the command applied last
    step = 0.0  # the station's own step of a period, its recent largest (s of wall time)
    ticks = tick_times(scenario)
    sent, deadline = np.zeros(len(ticks)), np.full(len(ticks), np.nan)  # perf_counter s
    for k, t in enumerate(ticks):
        if k == 0:
            pass  # Initialize's context at t = 0, before the tick's updates (module docstring)
        elif lockstep:
            simulator.AdvanceTo(t)
        elif delay == 0:  # simulated within the last period: the status goes out on its tick
            time.sleep(max(0.0, start + t - time.perf_counter()))
        else:  # simulated too; the commands on their way are heard until the tick
            link.wait_until(commands, lambda: False, max(0.0, start + t - time.perf_counter()))
        sent[k] = time.perf_counter()
        publish_tick()
        if k == 0 or (lockstep and not lost):  # say it again until it is answered
            until = sent[k] + (spec.start_timeout if k == 0 else spec.lockstep_timeout)
            while not link.wait_until(commands, lambda: answered(t), RESEND_S) \
                    and time.perf_counter() < until:
                publish_tick()
            if k == 0 and not answered(t):
                raise BusError(f"no command from the controller within "
                               f"station.start_timeout ({spec.start_timeout:g} s)")
            if k == 0:
                start = sent[k] = time.perf_counter() - t  # the wall clock starts at the answer
        elif delay == 0:  # the command answering t_k, while the period's step still fits
            link.wait_until(commands, lambda: answered(t),
                            max(0.0, start + t + period - step - time.perf_counter()))
        else:
            link[COMMAND_CHANNEL].HandleSubscriptions(0)  # what is in, without waiting
        # over [t_k, t_k+1): the newest answer of t_k-delay or before (late ones too, real
        # time), never an older one's repeat; until the first, no torque (the in-process
        # DiscreteTimeDelay's zeros)
        if (due := k - delay) >= 0:
            deadline[due] = time.perf_counter()
            ready = [c for c in pending if applied - 1 <= c.utime <= utime(ticks[due]) + 1]
            if ready:
                command = max(ready, key=lambda c: c.utime)
                command_port.FixValue(root, command.torque)
                applied = command.utime
            pending[:] = [c for c in pending if c.utime > utime(ticks[due]) + 1]
        lost = lost or (lockstep and not answered(t))
        # how far the newest valid command lags the one due now (t_k-delay), to the µs
        behind = round(t - delay * period - newest[0] * 1e-6, 6)
        if log.stop_time is None and (lost or behind > spec.command_timeout):
            log.stop_time = t
            log.stop_cause = (f"no command within station.lockstep_timeout "
                              f"({spec.lockstep_timeout:g} s of wall time)" if lost else
                              f"no command for {1e3 * behind:.1f} ms > "
                              f"station.command_timeout")
            stop_port.FixValue(root, [1.0])
        if not lockstep and k + 1 < len(ticks):  # the next period, ahead of its tick
            begin = time.perf_counter()
            simulator.AdvanceTo(ticks[k + 1])
            step = max(STEP_RESERVE_DECAY * step, time.perf_counter() - begin)
    simulator.AdvanceTo(scenario.run_duration)
    log.traffic = [(wall - start, u, verdict) for wall, u, verdict in log.traffic]
    deadlines(log, ticks, sent - start, deadline - start,
              {u: a - start for u, a in arrival.items()})
    logs = {key: logger.FindLog(root) for key, logger in systems["loggers"].items()}
    count = min(entry.num_samples() for entry in logs.values())
    log.t = logs["state"].sample_times()[:count]
    log.state, log.torque = (logs[key].data()[:, :count].T for key in ("state", "torque"))
    log.person = logs["person"].data()[:, :count].T if "person" in logs else \
        np.zeros((count, 0))
    log.truth = logs["truth"].data()[:, :count].T if "truth" in logs else None
    return log


def first_arrival(arrival: dict[int, float], t: float) -> float | None:
    """When the command answering t first came (its utime within ±1 µs, as bus.matches),
    or None: a lookup, since the station asks for it while it waits."""
    u = utime(t)
    return next((arrival[v] for v in (u, u - 1, u + 1) if v in arrival), None)


def deadlines(log: StationLog, ticks: np.ndarray, sent: np.ndarray, deadline: np.ndarray,
              arrival: dict[int, float]) -> None:
    """Each tick's status time, the round trip to its answer's first arrival (NaN: none)
    and whether that answer missed its deadline (the station's choice of what to apply for
    it; the last control_delay ticks have none and are not counted)."""
    log.sent = list(sent)
    for t, out, due in zip(ticks, sent, deadline, strict=True):
        came = first_arrival(arrival, t)
        came = math.nan if came is None else came
        log.round_trip.append(came - out)
        if np.isfinite(due):
            log.missed.append(not came <= due)


def station_process(scenario: Scenario, url: str, suffix: str, lockstep: bool,
                    log_file: Path) -> StationLog:
    """`lwa4-sim station`: open the bus (its probe first), run, save the log to `log_file`."""
    with collector_paused():
        log = run_station(scenario, Bus(url, suffix), lockstep)
    save_log(log_file, {"t": log.t, "state": log.state, "torque": log.torque,
                        "person": log.person, **({} if log.truth is None else
                                                 {"truth": log.truth}),
                        "sent": np.array(log.sent),
                        "round_trip": np.array(log.round_trip), "missed": np.array(log.missed),
                        "traffic": np.array([(w, u) for w, u, _ in log.traffic]).reshape(-1, 2)},
             {"stop_time": log.stop_time, "stop_cause": log.stop_cause,
              "refused": dict(log.refused), "verdicts": [v for _, _, v in log.traffic]})
    return log
