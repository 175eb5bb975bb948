"""The controller process (`lwa4-sim control`): the scenario's trajectory, objective, law
and safety filter (simulation/diagram.add_controls), fed from the station's status and
skeleton channels and publishing a torque command (Drake's lcmt_iiwa_command) for each
status.

Its diagram has no continuous state and is stepped by hand, once a status: the periodic
discrete update (the scaled path's) of the tick answered last, at that tick's inputs, as a
simulator would; then the subscribers take the newest messages (their forced update) and
the command is published with the context at the status's time (its utime). So a lockstep
run reproduces the in-process one bit for bit, and a repeated status (the station sends it
again when an answer is lost: LCM drops some messages sent back to back) is answered with
the very same command. Real time: the newest status is answered (the
skipped ones are counted); with none for longer than station.status_timeout, the
controller holds its last command (the station holds it) and then stops commanding, and
says so. In lockstep it waits station.lockstep_timeout of wall time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from drake import lcmt_iiwa_command, lcmt_iiwa_status, lcmt_scope
from pydrake.common.value import AbstractValue
from pydrake.manipulation import IiwaCommandSender, IiwaStatusReceiver
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem, TriggerType
from pydrake.systems.lcm import LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import Multiplexer

from lwa4_drake.control.law.kernels import OK
from lwa4_drake.hardware import bus
from lwa4_drake.hardware.collector import collector_paused
from lwa4_drake.hardware.logfile import save_log
from lwa4_drake.hardware.station import check_over_lcm, tick_times
from lwa4_drake.person.body import POSE_NAMES
from lwa4_drake.simulation.diagram import Controls, add_controls, scene_model
from lwa4_drake.simulation.scenario import Scenario
from lwa4_drake.simulation.scene import add_model_scene
from lwa4_drake.simulation.simulate import resolve_gain


class SkeletonReceiver(LeafSystem):
    """lcmt_scope (the skeleton channel) -> its values, a vector of `size`."""

    def __init__(self, size: int) -> None:
        super().__init__()
        message = self.DeclareAbstractInputPort("lcmt_scope", AbstractValue.Make(lcmt_scope()))
        self.DeclareVectorOutputPort("skeleton", size, lambda context, out: out.SetFromVector(
            np.asarray(message.Eval(context).value, dtype=float)))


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
    """The controller's diagram: status (and skeleton) subscribers, the scene's model, the
    controls, the command publisher; and its bus systems by name."""
    builder = DiagramBuilder()
    status = builder.AddNamedSystem("status_subscriber", LcmSubscriberSystem.Make(
        bus.STATUS_CHANNEL, lcmt_iiwa_status, link[bus.STATUS_CHANNEL], use_cpp_serializer=True))
    receiver = builder.AddNamedSystem("status_receiver", IiwaStatusReceiver(7))
    builder.Connect(status.get_output_port(), receiver.get_input_port())
    n = receiver.GetOutputPort("position_measured").size()
    state = builder.AddNamedSystem("measured_state", Multiplexer([n, n]))
    builder.Connect(receiver.GetOutputPort("position_measured"), state.get_input_port(0))
    builder.Connect(receiver.GetOutputPort("velocity_estimated"), state.get_input_port(1))
    subscribers = {"status": status}
    skeleton = None
    if scenario.person.enabled:
        subscribers["skeleton"] = builder.AddNamedSystem(
            "skeleton_subscriber",
            LcmSubscriberSystem.Make(bus.SKELETON_CHANNEL, lcmt_scope,
                                     link[bus.SKELETON_CHANNEL]))
        tracker = builder.AddNamedSystem("skeleton_receiver",
                                         SkeletonReceiver(3 * len(POSE_NAMES)))
        builder.Connect(subscribers["skeleton"].get_output_port(), tracker.get_input_port())
        skeleton = tracker.get_output_port()
    scene = add_model_scene(builder, scenario, state.get_output_port(), skeleton)
    measured = state.get_output_port()  # the truth is not the controller's to know
    controls = add_controls(builder, scenario, scene, measured, measured,
                            *scene_model(scenario, scene))
    sender = builder.AddNamedSystem("command_sender", IiwaCommandSender(n))
    builder.Connect(receiver.GetOutputPort("position_measured"), sender.GetInputPort("position"))
    builder.Connect(controls.torque, sender.GetInputPort("torque"))
    publisher = builder.AddNamedSystem("command_publisher", LcmPublisherSystem.Make(
        bus.COMMAND_CHANNEL, lcmt_iiwa_command, link[bus.COMMAND_CHANNEL], use_cpp_serializer=True,
        publish_triggers={TriggerType.kForced}))
    builder.Connect(sender.get_output_port(), publisher.get_input_port())
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}_controller")
    return diagram, controls, {"subscribers": subscribers, "publisher": publisher}


def run_controller(scenario: Scenario, link: bus.Bus, lockstep: bool) -> ControllerLog:
    """Answer the station's statuses for the scenario's duration."""
    check_over_lcm(scenario)
    diagram, controls, systems = build_controller(scenario, link)
    root = diagram.CreateDefaultContext()
    subscribers = [(s, s.GetMyContextFromRoot(root)) for s in systems["subscribers"].values()]
    publisher = systems["publisher"]
    publisher_context = publisher.GetMyContextFromRoot(root)
    discrete = root.num_discrete_state_groups() > 0
    heard: list[int] = []  # the statuses' utimes, and the skeletons'
    skeletons: set[int] = set()
    link[bus.STATUS_CHANNEL].Subscribe(bus.STATUS_CHANNEL,
                  lambda data: heard.append(lcmt_iiwa_status.decode(data).utime))
    skeletons_heard = "skeleton" in systems["subscribers"]
    if skeletons_heard:
        link[bus.SKELETON_CHANNEL].Subscribe(bus.SKELETON_CHANNEL,
                      lambda data: skeletons.add(lcmt_scope.decode(data).utime))
    log, spec = ControllerLog(), scenario.station
    channels = [bus.STATUS_CHANNEL] + ([bus.SKELETON_CHANNEL] if skeletons_heard else [])
    times = tick_times(scenario)
    last = None  # the tick answered last: its discrete update is still to be applied
    while (k := 0 if last is None else last + 1) < len(times):
        timeout = spec.start_timeout if k == 0 else \
            spec.lockstep_timeout if lockstep else spec.status_timeout

        def ready() -> bool:
            """A status of t_k or later (in lockstep with its skeleton); a repeated status
            of the tick answered last is answered again, with the same command."""
            if last is not None and any(bus.matches(u, times[last]) for u in heard):
                publisher.ForcedPublish(publisher_context)
            heard[:] = [u for u in heard if u >= times[k] * 1e6 - 1]
            return bool(heard) and (not lockstep or "skeleton" not in systems["subscribers"]
                                    or any(bus.matches(u, times[k]) for u in skeletons))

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
        if discrete and last is not None:  # the last tick's update, then the skipped ones'
            for i in range(last, j):
                root.SetTime(times[i])
                root.SetDiscreteState(diagram.EvalUniquePeriodicDiscreteUpdate(root))
        log.skipped += j - k
        for subscriber, context in subscribers:
            subscriber.ExecuteForcedEvents(context)
        root.SetTime(times[j])
        if last is None:
            log.gain = resolve_gain(scenario, controls.objective, root)
            controls.objective.set_gain(controls.objective.GetMyContextFromRoot(root), log.gain)
        publisher.ForcedPublish(publisher_context)
        log.compute.append(time.perf_counter() - begin)
        log.t.append(times[j])
        for key, port in controls.logged.items():
            log.rows.setdefault(key, []).append(port.Eval(port.get_system().GetMyContextFromRoot(
                root)).copy())
        if controls.controller.tick(controls.controller.GetMyContextFromRoot(root)).status != OK:
            log.status, log.message = "diverged", f"the controller's tick at t = {times[j]:.4f} s"
            break
        last = j
        skeletons = {u for u in skeletons if u >= newest - 1}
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
