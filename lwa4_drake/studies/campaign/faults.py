"""Fault levels of a campaign (`lwa4-sim campaign --faults`, issue 21): the scene as a camera
sees it and the arm as it really is, one setting at a time from the default sensing, and
together. A method run at a level is named "PRESET@LEVEL"; its overrides are the preset's,
then the level's."""

from __future__ import annotations

from lwa4_drake.common.errors import ScenarioError

#: The default sensing (perception/observer.py's defaults: 30 Hz, 50 ms late, 3 mm of noise).
SENSING = ("perception.enabled=true",)
PAYLOAD = ("model_error.payload_mass=0.3",)
FRICTION = ("model_error.friction=true",)
WORST_SENSING = (*SENSING, "perception.latency=0.15", "perception.noise=0.01")
#: Integral action for the arm's own errors (control.gains.ki; s³ + 200 s² + 200 s + ki).
INTEGRAL = ("control.gains.ki=2000",)
#: A disturbance observer whose estimate the torque cancels (control/law/
#: disturbance_observer.py): 5 ms, since friction turns with every joint's reversal (20 ms
#: let scene 27 of seed 0 come 2.6 mm inside d_s; 5 ms, 0.4 mm).
OBSERVER = ("control.disturbance_observer=0.005",)
#: Its Coulomb level per joint, turning with the joint's velocity (5 ms), and the joint
#: position barrier made overdamped (k₀ = 4/s², k₁ = 8/s: poles −0.54 and −7.5/s, real for
#: any realized/commanded acceleration ≥ 0.25): the observer's lag adds b (T + h) to each
#: joint's inertia, which nearly doubles the wrist's (3.6e-3 kg·m² at 0.5 N·m·s/rad), and the
#: critically damped barrier (a double pole at −4/s) then overshoots the limit.
COULOMB = ("control.coulomb_observer=0.005", "safety.position_k0=4.0")
#: With the load at the tool estimated too (0.2 s), so that the model holds its inertia, a
#: robot-side margin Z_r of 2 mm, and the speed rows aiming at 0.90 of the URDF's speeds: what
#: the observer leaves (viscous friction lags by b (T + h) q̈) is an acceleration error ε,
#: which leaves h ≥ −ε/k₀ and a joint speed up to ε/k_v past its target (README, "Model
#: error").
IDENTIFIED = (*COULOMB, "control.load_observer=0.2", "safety.robot_margin=0.002",
              "safety.speed_target=0.9")

FAULT_LEVELS: dict[str, tuple[str, ...]] = {
    "perfect": (),
    "sensing": SENSING,
    "noise0": (*SENSING, "perception.noise=0.0"),
    "noise10": (*SENSING, "perception.noise=0.01"),
    "latency0": (*SENSING, "perception.latency=0.0"),
    "latency150": (*SENSING, "perception.latency=0.15"),
    "dropout0.2": (*SENSING, "perception.dropout=0.2"),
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
    "default+identified": (*SENSING, *PAYLOAD, *FRICTION, *OBSERVER, *IDENTIFIED),
    "worst+identified": (*WORST_SENSING, *PAYLOAD, *FRICTION, *OBSERVER, *IDENTIFIED),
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
