"""How a run is integrated: fixed-step RK3, steps of at most 1 ms landing on every control
sample (shared by `simulate` and the DiffIK peer)."""

from __future__ import annotations

import math

from pydrake.systems.analysis import SimulatorConfig

from lwa4_drake.simulation.scenario import Scenario

#: Longest integration step (s); the control period is split into equal steps no longer.
MAX_INTEGRATION_STEP_S = 1e-3


def integration_step(control_period: float) -> float:
    return control_period / math.ceil(control_period / MAX_INTEGRATION_STEP_S - 1e-9)


def simulator_config(scenario: Scenario) -> SimulatorConfig:
    """Fixed-step RK3, steps of at most 1 ms landing on every control sample."""
    return SimulatorConfig(
        integration_scheme="runge_kutta3",
        max_step_size=integration_step(scenario.control.period),
        use_error_control=False,
        publish_every_time_step=False,
    )
