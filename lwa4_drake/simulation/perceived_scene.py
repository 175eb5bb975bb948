"""The perceived scene's wiring: the truth the camera looks at, and the ObservedScene block
(perception/observer.py) that the control sees it through."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Multiplexer

from lwa4_drake.geometry.critical_points import MOTION_SIZE, PairTable
from lwa4_drake.perception.observer import ObservedScene, SensorSettings
from lwa4_drake.person.motion_source import PersonMotion
from lwa4_drake.simulation.scenario import Scenario


def sensor_settings(scenario: Scenario) -> SensorSettings:
    p = scenario.perception
    return SensorSettings(p.rate, p.latency, p.noise, p.dropout, p.stale_after,
                          p.max_acceleration, p.margin_sigmas, p.seed,
                          tuple(p.outage) if p.outage else None)


def add_observer(builder: DiagramBuilder, scenario: Scenario, table: PairTable,
                 person: PersonMotion | None) -> ObservedScene:
    """The ObservedScene of `table`'s obstacles (the static spheres, known not to move, then
    the body parts), its true_motion input fed with the truth."""
    static = np.array([not ob.moving for ob in table.obstacles])
    observer = builder.AddNamedSystem("observed_scene", ObservedScene(
        sensor_settings(scenario), static, table.obstacle_of_pair, scenario.control.period))
    spheres = builder.AddNamedSystem("static_obstacles", ConstantVectorSource(
        table.static_motion.ravel()))
    if person is None:
        builder.Connect(spheres.get_output_port(), observer.true_motion_port)
        return observer
    truth = builder.AddNamedSystem("true_motion", Multiplexer(
        [table.static_motion.size, MOTION_SIZE * table.num_moving]))
    builder.Connect(spheres.get_output_port(), truth.get_input_port(0))
    builder.Connect(person.GetOutputPort("body_motion"), truth.get_input_port(1))
    builder.Connect(truth.get_output_port(0), observer.true_motion_port)
    return observer
