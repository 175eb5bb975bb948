"""The perceived scene's wiring: the truth the cameras look at (perception/camera.py), and
the ObservedScene blocks (perception/observer.py) that the control sees it through."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from pydrake.systems.framework import DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import ConstantVectorSource, Multiplexer

from lwa4_drake.geometry.critical_points import MOTION_SIZE, PairTable
from lwa4_drake.perception.fused_view import FusedView
from lwa4_drake.perception.camera import Camera, SensorSettings
from lwa4_drake.perception.observer import ObservedScene
from lwa4_drake.person.head import HEAD_PARTS
from lwa4_drake.person.motion_bounds import part_accelerations
from lwa4_drake.person.motion_source import PersonMotion
from lwa4_drake.simulation.scenario import Scenario


#: The body parts the face camera watches, when there is one (perception.face): the head's.
FACE_PARTS = HEAD_PARTS
#: The face camera's stream of noise and losses (perception/camera.py, SensorSettings).
FACE_STREAM = 1
#: Each camera's tracker block.
TRACKER_NAMES = {"body": "observed_scene", "face": "observed_face"}


def sensor_settings(scenario: Scenario) -> SensorSettings:
    p = scenario.perception
    return SensorSettings(p.rate, p.latency, p.noise, p.dropout, p.stale_after,
                          p.max_acceleration, p.margin_sigmas, p.seed,
                          tuple(p.outage) if p.outage else None)


def face_sensor_settings(scenario: Scenario) -> SensorSettings:
    """The face camera: its own rate, latency and noise, the body camera's other settings."""
    body, face = sensor_settings(scenario), scenario.perception.face
    return replace(body, rate=face.rate, latency=face.latency, noise=face.noise,
                   stream=FACE_STREAM)


def camera_settings(scenario: Scenario, table: PairTable) -> dict[str, SensorSettings]:
    """The scenario's cameras by name: the body camera, and with perception.face the face
    camera (if the table has a part of the head)."""
    cameras = {"body": sensor_settings(scenario)}
    if scenario.perception.face.enabled and face_obstacles(table).any():
        cameras["face"] = face_sensor_settings(scenario)
    return cameras


def face_obstacles(table: PairTable) -> np.ndarray:
    """(m,): the obstacles the face camera watches."""
    return np.array([ob.moving and ob.name in FACE_PARTS for ob in table.obstacles])


def add_cameras(builder: DiagramBuilder, scenario: Scenario, table: PairTable,
                person: PersonMotion | None) -> dict[str, OutputPort]:
    """Each camera (perception/camera.py) looking at the truth of `table`'s obstacles (the
    static spheres, then the body parts); their `frames` ports by camera name."""
    truth = builder.AddNamedSystem("static_obstacles", ConstantVectorSource(
        table.static_motion.ravel())).get_output_port()
    if person is not None:
        motion = builder.AddNamedSystem("true_motion", Multiplexer(
            [table.static_motion.size, MOTION_SIZE * table.num_moving]))
        builder.Connect(truth, motion.get_input_port(0))
        builder.Connect(person.GetOutputPort("body_motion"), motion.get_input_port(1))
        truth = motion.get_output_port(0)
    frames = {}
    for name, sensor in camera_settings(scenario, table).items():
        camera = builder.AddNamedSystem(f"{name}_camera", Camera(
            sensor, len(table.obstacles), scenario.control.period))
        builder.Connect(truth, camera.true_motion_port)
        frames[name] = camera.get_output_port()
    return frames


def add_view(builder: DiagramBuilder, scenario: Scenario, table: PairTable,
             frames: dict[str, OutputPort]) -> LeafSystem:
    """The view the control has of `table`'s obstacles from the cameras' `frames`: the
    ObservedScene of the body camera, or with a face camera the FusedView of it and the face
    camera's."""
    static = np.array([not ob.moving for ob in table.obstacles])
    p = scenario.perception
    accelerations = np.zeros(len(static))  # a static obstacle's margin assumes none
    accelerations[~static] = part_accelerations(
        [ob.name for ob in table.obstacles if ob.moving],
        p.part_bounds, p.max_acceleration)
    observers = []
    for name, sensor in camera_settings(scenario, table).items():
        observer = builder.AddNamedSystem(TRACKER_NAMES[name], ObservedScene(
            sensor, static, table.obstacle_of_pair, scenario.control.period, accelerations))
        builder.Connect(frames[name], observer.frames_port)
        observers.append(observer)
    if len(observers) == 1:
        return observers[0]
    view = builder.AddNamedSystem("fused_view", FusedView(face_obstacles(table),
                                                          table.obstacle_of_pair))
    for camera, observer in zip(("body", "face"), observers, strict=True):
        for output, suffix in (("estimated_motion", "motion"), ("pair_margin", "margin"),
                               ("stale", "stale")):
            builder.Connect(observer.GetOutputPort(output),
                            view.GetInputPort(f"{camera}_{suffix}"))
    builder.Connect(observers[0].GetOutputPort("perception_log"), view.GetInputPort("body_log"))
    return view
