"""The controller process (`lwa4-sim control`): the scenario's trajectory, objective, law
and safety filter (simulation/diagram.add_controls), its observers and, with perception,
its trackers, fed from the station's status and its skeleton or cameras' channels and
publishing a torque command (Drake's lcmt_iiwa_command) for each status.

Its diagram has no continuous state and is stepped by hand, once a status, as a simulator
would: the subscribers take the newest messages (their forced update; the skeleton, which
the loop decodes anyway for its utime, is fixed on the diagram's `skeleton` input, and each
camera's frames heard for the tick on its `NAME_frames` input: CameraInlet), the
command is computed with the context at the status's time (its utime) and published, and
then, while the next status is awaited, the periodic discrete update (the scaled path's,
the filter's measured error) is applied at that tick's inputs, and the next tick's path,
which depends on its state and the time alone, is computed at the next tick's time. So a
lockstep run reproduces the in-process one bit for bit, neither the update nor the path is
in the status-to-command time, and no block is computed twice a tick (the context's time is
set once a tick: setting it invalidates every cache; a real-time tick that skips ahead sets
it again). A repeated status (the station sends it again when an answer is
lost: LCM drops some messages sent back to back) is answered with the very same bytes.
Real time: the newest status is answered and the skipped ones are counted; a skipped tick
makes no update, so the scaled path holds for it (the schedule gives way). Made at the
inputs in hand, each skipped update cost a whole tick of computing (its time invalidates
every cache), so a controller that had fallen behind took tens of ticks to catch up
(measured: a 15 ms stall, then 6.6, 3.3, 2.1 ms ticks). With no status for longer than
station.status_timeout, the controller holds its last command (the station holds it) and
then stops commanding, and says so. In lockstep it waits station.lockstep_timeout of wall
time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from drake import lcmt_iiwa_status, lcmt_scope
from pydrake.manipulation import IiwaStatusReceiver
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.lcm import LcmSubscriberSystem
from pydrake.systems.primitives import ConstantVectorSource, Multiplexer, PassThrough

from lwa4_drake.control.law.kernels import OK
from lwa4_drake.hardware import bus
from lwa4_drake.hardware.collector import collector_paused
from lwa4_drake.hardware.logfile import save_log
from lwa4_drake.hardware.messages import command_bytes, status_utime
from lwa4_drake.hardware.station import check_over_lcm, tick_times
from lwa4_drake.perception.camera import (
    FRAME_COUNTS,
    SensorSettings,
    arrived_frames,
    frames_size,
    has_arrival,
)
from lwa4_drake.person.body import POSE_NAMES
from lwa4_drake.simulation.diagram import (
    Controls,
    add_controls,
    add_disturbance_observer,
    scene_model,
)
from lwa4_drake.simulation.perceived_scene import camera_settings
from lwa4_drake.simulation.scenario import Scenario
from lwa4_drake.simulation.scene import add_model_scene
from lwa4_drake.simulation.simulate import resolve_gain


@dataclass
class ControllerLog:
    """The controller's log rows, one a tick it answered, and its per-tick compute time."""

    t: list[float] = field(default_factory=list)
    rows: dict[str, list[np.ndarray]] = field(default_factory=dict)
    compute: list[float] = field(default_factory=list)  # s of wall time a tick
    skipped: int = 0  # statuses not answered (real time: a newer one was there)
    gain: float = 0.0
    status: str = "ok"
    message: str = ""


def build_controller(scenario: Scenario, link: bus.Bus) -> tuple[Diagram, Controls, dict]:
    """The controller's diagram: the status subscriber, the scene's model (its person posed
    by the exported `skeleton` input, or with perception seen through the cameras' frames,
    the exported inputs `NAME_frames`), the controls and their disturbance observer (on the
    torque the status reports applied); and the ports the loop reads."""
    builder = DiagramBuilder()
    status = builder.AddNamedSystem("status_subscriber", LcmSubscriberSystem.Make(
        bus.STATUS_CHANNEL, lcmt_iiwa_status, link[bus.STATUS_CHANNEL], use_cpp_serializer=True))
    receiver = builder.AddNamedSystem("status_receiver", IiwaStatusReceiver(7))
    builder.Connect(status.get_output_port(), receiver.get_input_port())
    n = receiver.GetOutputPort("position_measured").size()
    state = builder.AddNamedSystem("measured_state", Multiplexer([n, n]))
    builder.Connect(receiver.GetOutputPort("position_measured"), state.get_input_port(0))
    builder.Connect(receiver.GetOutputPort("velocity_estimated"), state.get_input_port(1))
    perceived = scenario.perception.enabled
    skeleton = None
    if scenario.person.enabled:
        size = 3 * len(POSE_NAMES)
        if perceived:  # the model's person at rest, which nothing reads: the frames carry him
            skeleton = builder.AddNamedSystem("person_unseen", ConstantVectorSource(
                np.zeros(size))).get_output_port()
        else:
            tracker = builder.AddNamedSystem("skeleton", PassThrough(size))
            builder.ExportInput(tracker.get_input_port(), "skeleton")
            skeleton = tracker.get_output_port()
    measured = state.get_output_port()  # the truth is not the controller's to know
    scene = add_model_scene(builder, scenario, measured, skeleton)
    table, chain, q0, tip0 = scene_model(scenario, scene)
    cameras = camera_settings(scenario, table) if perceived else {}
    frames = None
    if perceived:
        frames = {}
        for name, sensor in cameras.items():
            inlet = builder.AddNamedSystem(f"{name}_frames", PassThrough(
                frames_size(sensor, len(table.obstacles))))
            builder.ExportInput(inlet.get_input_port(), f"{name}_frames")
            frames[name] = inlet.get_output_port()
    controls = add_controls(builder, scenario, scene, measured, None, table, chain, q0, tip0,
                            frames)
    add_disturbance_observer(builder, scenario, scene.plant, controls, measured,
                             receiver.GetOutputPort("torque_commanded"))
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}_controller")
    return diagram, controls, {"status_subscriber": status,
                               "position": receiver.GetOutputPort("position_measured"),
                               "cameras": cameras,
                               "obstacles": len(table.obstacles)}


class CameraInlet:
    """One camera's frames as the controller hears them (lcmt_scope of perception/camera.py's
    `frames` vectors, stamped with their arrival tick) and fixes them on the diagram's
    input: at each tick answered, every frame heard for it or before and not yet given, in
    the order of capture, with the camera's newest counts; else none."""

    def __init__(self, sensor: SensorSettings, obstacles: int, port, root) -> None:
        self.sensor, self.obstacles, self.port, self.root = sensor, obstacles, port, root
        self.heard: dict[int, np.ndarray] = {}  # by utime
        self.given = -1  # the newest message's utime given: its repeats are not heard
        self.counts = np.zeros(FRAME_COUNTS)
        self.empty = True  # the input holds no frame
        self.fix([])

    def hear(self, data: bytes) -> None:
        message = lcmt_scope.decode(data)
        if message.utime > self.given:  # (the station repeats a tick's messages)
            self.heard[message.utime] = np.asarray(message.value)

    def has(self, t: float) -> bool:
        return any(bus.matches(u, t) for u in self.heard)

    def give(self, t: float) -> None:
        """Fix the frames heard for t or before."""
        due = sorted(u for u in self.heard if u <= bus.utime(t) + 1)
        if not due and self.empty:
            return
        messages = [self.heard.pop(u) for u in due]
        if messages:
            self.given, self.counts = due[-1], messages[-1][:FRAME_COUNTS]
        self.fix(messages)

    def fix(self, messages: list[np.ndarray]) -> None:
        captures, points = [], []
        for message in messages:
            c, p = arrived_frames(message, self.sensor, self.obstacles)
            captures.append(c)
            points.append(p)
        vector = np.full(frames_size(self.sensor, self.obstacles), np.nan)
        vector[:FRAME_COUNTS] = self.counts
        if messages:
            captures, points = np.concatenate(captures), np.concatenate(points)
            order = np.argsort(captures)[-self.sensor.slots:]  # (more: the newest)
            slots = vector[FRAME_COUNTS:].reshape(self.sensor.slots, -1)
            slots[:order.size, 0], slots[:order.size, 1:] = captures[order], points[order]
        self.empty = not has_arrival(vector)
        self.port.FixValue(self.root, vector)


def run_controller(scenario: Scenario, link: bus.Bus, lockstep: bool) -> ControllerLog:
    """Answer the station's statuses for the scenario's duration."""
    check_over_lcm(scenario)
    diagram, controls, systems = build_controller(scenario, link)
    root = diagram.CreateDefaultContext()
    status = systems["status_subscriber"]
    status_context = status.GetMyContextFromRoot(root)
    position = systems["position"]
    position_context = position.get_system().GetMyContextFromRoot(root)
    torque_context = controls.torque.get_system().GetMyContextFromRoot(root)
    path = controls.trajectory.get_output_port(0)  # the desired motion (and the path state)
    path_context = controls.trajectory.GetMyContextFromRoot(root)
    command = link[bus.COMMAND_CHANNEL]
    discrete = root.num_discrete_state_groups() > 0
    heard: list[int] = []  # the statuses' utimes
    skeletons: dict[int, np.ndarray] = {}  # the skeletons heard, by utime
    link[bus.STATUS_CHANNEL].Subscribe(bus.STATUS_CHANNEL,
                                       lambda data: heard.append(status_utime(data)))
    tracked = scenario.person.enabled and not scenario.perception.enabled
    if tracked:
        def hear_skeleton(data: bytes) -> None:
            message = lcmt_scope.decode(data)
            skeletons[message.utime] = np.asarray(message.value)

        link[bus.SKELETON_CHANNEL].Subscribe(bus.SKELETON_CHANNEL, hear_skeleton)
        skeleton_input = diagram.GetInputPort("skeleton")
    cameras = {name: CameraInlet(sensor, systems["obstacles"],
                                 diagram.GetInputPort(f"{name}_frames"), root)
               for name, sensor in systems["cameras"].items()}
    for name, inlet in cameras.items():
        link[bus.CAMERA_CHANNELS[name]].Subscribe(bus.CAMERA_CHANNELS[name], inlet.hear)
    log, spec = ControllerLog(), scenario.station
    channels = [bus.STATUS_CHANNEL] + ([bus.SKELETON_CHANNEL] if tracked else []) + [
        bus.CAMERA_CHANNELS[name] for name in cameras]
    times = tick_times(scenario)
    last, answer = None, b""  # the tick answered last (its update applied), its command
    while (k := 0 if last is None else last + 1) < len(times):
        timeout = spec.start_timeout if k == 0 else \
            spec.lockstep_timeout if lockstep else spec.status_timeout

        def ready() -> bool:
            """A status of t_k or later (in lockstep with its skeleton or every camera's
            message of t_k; in real time, the first with a skeleton in hand); a repeated
            status of the tick answered last is answered again, with the same command."""
            if last is not None and any(bus.matches(u, times[last]) for u in heard):
                command.Publish(bus.COMMAND_CHANNEL, answer)
            heard[:] = [u for u in heard if u >= times[k] * 1e6 - 1]
            if lockstep:
                skeleton = any(bus.matches(u, times[k]) for u in skeletons)
                frames = all(inlet.has(times[k]) for inlet in cameras.values())
            else:
                skeleton, frames = last is not None or bool(skeletons), True
            return bool(heard) and (not tracked or skeleton) and frames

        if not link.wait_until(channels, ready, timeout):
            log.status, log.message = "stale", (
                f"no status for {timeout:g} s at t = {times[k]:.4f} s: stopped commanding")
            break
        newest = max(heard)
        heard.clear()
        j = int(np.searchsorted(times, newest * 1e-6 - 1e-6))  # real time: the newest
        if not bus.matches(newest, times[j]) or (lockstep and j != k):
            raise bus.BusError(f"status stamped {newest} µs, expected t = {times[k]:.6f} s")
        begin = time.perf_counter()
        log.skipped += j - k  # real time: their updates are not made (the docstring)
        status.ExecuteForcedEvents(status_context)
        if tracked and skeletons:
            skeleton_input.FixValue(root, skeletons[max(skeletons)])
        for inlet in cameras.values():
            inlet.give(times[j])
        if root.get_time() != times[j]:  # (else set after the last tick, the path computed)
            root.SetTime(times[j])
        if last is None:
            log.gain = resolve_gain(scenario, controls.objective, root)
            controls.objective.set_gain(controls.objective.GetMyContextFromRoot(root), log.gain)
        # (IiwaCommandSender's fields: utime truncated, the measured positions, the torques)
        answer = command_bytes(bus.utime(times[j]), position.Eval(position_context),
                               controls.torque.Eval(torque_context))
        command.Publish(bus.COMMAND_CHANNEL, answer)
        log.compute.append(time.perf_counter() - begin)
        log.t.append(times[j])
        for key, port in controls.logged.items():
            log.rows.setdefault(key, []).append(port.Eval(port.get_system().GetMyContextFromRoot(
                root)).copy())
        if controls.controller.tick(controls.controller.GetMyContextFromRoot(root)).status != OK:
            log.status, log.message = "diverged", f"the controller's tick at t = {times[j]:.4f} s"
            break
        if discrete:  # this tick's update, at its inputs, before the next status
            root.SetDiscreteState(diagram.EvalUniquePeriodicDiscreteUpdate(root))
        last = j
        if j + 1 < len(times):  # the next tick's path, from its state and time alone
            root.SetTime(times[j + 1])
            path.Eval(path_context)
        skeletons = {u: value for u, value in skeletons.items() if u >= newest - 1}
    return log


def controller_process(scenario: Scenario, url: str, suffix: str, lockstep: bool,
                       log_file: Path) -> ControllerLog:
    """`lwa4-sim control`: open the bus (its probe first), run, save the log to `log_file`."""
    with collector_paused():
        log = run_controller(scenario, bus.Bus(url, suffix), lockstep)
    save_log(log_file, {"t": np.array(log.t), "compute": np.array(log.compute),
                        **{key: np.array(rows) for key, rows in log.rows.items()}},
             {"gain": log.gain, "skipped": log.skipped, "status": log.status,
              "message": log.message})
    return log
