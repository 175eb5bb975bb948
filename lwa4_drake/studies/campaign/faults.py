"""Fault levels of a campaign (`lwa4-sim campaign --faults`): the scene as a camera sees it
and the arm as it really is, one setting at a time from the default sensing, and together. A
method run at a level is named "PRESET@LEVEL"; its overrides are the preset's, then the
level's. The controller's answers to the arm's errors are the scenario presets'
(simulation/scenario/presets.py): `+identified` is the preset `real_arm`."""

from __future__ import annotations

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.simulation.scenario.presets import (
    COULOMB_OBSERVER,
    DISTURBANCE_OBSERVER,
    as_overrides,
    preset_overrides,
)

#: The default sensing (perception/observer.py's defaults: 30 Hz, 50 ms late, 3 mm of noise).
SENSING = ("perception.enabled=true",)
PAYLOAD = ("model_error.payload_mass=0.3",)
FRICTION = ("model_error.friction=true",)
WORST_SENSING = (*SENSING, "perception.latency=0.15", "perception.noise=0.01")
#: Integral action for the arm's own errors (control.gains.ki; s³ + 200 s² + 200 s + ki).
INTEGRAL = ("control.gains.ki=2000",)
OBSERVER = as_overrides(DISTURBANCE_OBSERVER)
COULOMB = as_overrides(COULOMB_OBSERVER)
#: The observer, its Coulomb level, the load, Z_r and the speed target (docs/guide/perception.md, "Model error").
IDENTIFIED = preset_overrides("real_arm")

FAULT_LEVELS: dict[str, tuple[str, ...]] = {
    "perfect": (),
    "sensing": SENSING,
    "noise0": (*SENSING, "perception.noise=0.0"),
    "noise10": (*SENSING, "perception.noise=0.01"),
    "latency0": (*SENSING, "perception.latency=0.0"),
    "latency150": (*SENSING, "perception.latency=0.15"),
    "dropout0.2": (*SENSING, "perception.dropout=0.2"),
    # a body camera of the depth cameras' class (RealSense: 60-90 Hz, 20-33 ms), its slower end
    "depth60": (*SENSING, "perception.rate=60", "perception.latency=0.033"),
    "payload": PAYLOAD,
    "friction": FRICTION,
    "payload+friction": (*PAYLOAD, *FRICTION),
    "payload+friction+ki": (*PAYLOAD, *FRICTION, *INTEGRAL),
    "payload+friction+observer": (*PAYLOAD, *FRICTION, *OBSERVER),
    "default": (*SENSING, *PAYLOAD, *FRICTION),
    "default+ki": (*SENSING, *PAYLOAD, *FRICTION, *INTEGRAL),
    "default+observer": (*SENSING, *PAYLOAD, *FRICTION, *OBSERVER),
    "default+coulomb": (*SENSING, *PAYLOAD, *FRICTION, *OBSERVER, *COULOMB),
    "worst": (*WORST_SENSING, *PAYLOAD, *FRICTION),
    "worst+observer": (*WORST_SENSING, *PAYLOAD, *FRICTION, *OBSERVER),
    "worst+coulomb": (*WORST_SENSING, *PAYLOAD, *FRICTION, *OBSERVER, *COULOMB),
    "default+identified": (*SENSING, *PAYLOAD, *FRICTION, *IDENTIFIED),
    "worst+identified": (*WORST_SENSING, *PAYLOAD, *FRICTION, *IDENTIFIED),
    "worst+margin5+observer": (*WORST_SENSING, *PAYLOAD, *FRICTION, *OBSERVER,
                               "perception.margin_sigmas=5"),
}
#: The sweeps a reader wants: violation rate against latency (s) and against noise (m).
SWEEPS = {"latency (ms)": {"latency0": 0.0, "sensing": 50.0, "latency150": 150.0},
          "noise (mm)": {"noise0": 0.0, "sensing": 3.0, "noise10": 10.0}}


def split_method(name: str) -> tuple[str, str | None]:
    """("PRESET", "LEVEL") of "PRESET@LEVEL"; (name, None) without a level."""
    preset, _, level = name.partition("@")
    return preset, level or None


def level_overrides(level: str | None) -> tuple[str, ...]:
    if level is None:
        return ()
    if level not in FAULT_LEVELS:
        raise ScenarioError(f"--faults: unknown level {level!r} (known: "
                            f"{', '.join(FAULT_LEVELS)})")
    return FAULT_LEVELS[level]


def with_faults(methods: list[str], levels: list[str]) -> list[str]:
    """Every method at every level, level by level."""
    for level in levels:
        level_overrides(level)
    return [f"{method}@{level}" for level in levels for method in methods]
