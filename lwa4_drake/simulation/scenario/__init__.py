"""The scenario: every setting of one run, as dataclasses loaded from YAML.

schema.py composes the sections (task.py: obstacles and trajectory; control.py: law,
           "ModelErrorSpec", "MonitorSpec", "ObstacleSpec", "PerceptionSpec", "PersonSpec",
           "Runtime", "SafetySpec", "Scenario", "StationSpec", "TrajectorySpec", "TrajectoryTarget",
           "YAML_TAG_KEY", "load_scenario", "resolve", "scenario_from_document",
           "scenario_yaml", "shipped_scenarios"]
range checks (checks.py); loading.py reads a file or document into them. The names below
are the scenario's face; import them from here. The section modules do without
`from __future__ import annotations`: yaml_load_typed reads their fields' types.
"""

from lwa4_drake.simulation.scenario.control import (
    AXES,
    AvoidanceSpec,
    ControllerKind,
    ControlSpec,
    DiffIkSpec,
    GainSpec,
    Runtime,
    SafetySpec,
)
from lwa4_drake.simulation.scenario.loading import (
    YAML_TAG_KEY,
    load_scenario,
    resolve,
    scenario_from_document,
    scenario_yaml,
    shipped_scenarios,
)
from lwa4_drake.simulation.scenario.model_error import ModelErrorSpec
from lwa4_drake.simulation.scenario.perception import PerceptionSpec
from lwa4_drake.simulation.scenario.person import MonitorSpec, PersonSpec
from lwa4_drake.simulation.scenario.schema import Scenario
from lwa4_drake.simulation.scenario.station import StationSpec
from lwa4_drake.simulation.scenario.task import (
    ObstacleSpec,
    TrajectorySpec,
    TrajectoryTarget,
)

__all__ = ["AXES", "AvoidanceSpec", "ControlSpec", "ControllerKind", "DiffIkSpec", "GainSpec",
           "ModelErrorSpec", "MonitorSpec", "ObstacleSpec", "PerceptionSpec", "PersonSpec",
           "Runtime", "SafetySpec", "Scenario", "StationSpec", "TrajectorySpec", "TrajectoryTarget",
           "YAML_TAG_KEY", "load_scenario", "resolve", "scenario_from_document",
           "scenario_yaml", "shipped_scenarios"]
