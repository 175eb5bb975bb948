"""Named presets: one word for a group of scenario settings.

A preset is data: dotted scenario key → value, the keys a `--set` names. A scenario file
names its presets under `presets:` (a list), and `lwa4-sim run NAME --preset P` adds more
after the file's. Precedence, lowest first: the schema's defaults, the presets in the order
named (a later one over an earlier), the scenario file's own keys, then `--set`. Loading
reads the presets into a Scenario and loads the file onto it (yaml_load_typed's
`defaults`), so a key the file gives itself wins over a preset's.

The campaign's methods are built from these (studies/campaign/methods.py: "M+safety+limits"
is method M with the presets safety and limits), and so are the controller halves of its
fault levels (studies/campaign/faults.py: `real_arm` is the controller of
`default+identified`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from lwa4_drake.common.errors import ScenarioError

Value = bool | int | float | str


@dataclass(frozen=True)
class Preset:
    """What a preset is for (one paragraph) and the settings it makes."""

    summary: str
    settings: Mapping[str, Value]


#: The run time (s) past `duration` that a path the filter slows may take to finish.
ALLOWED_DELAY_S = 10.0
#: A disturbance observer whose estimate the torque cancels (control/law/
#: disturbance_observer.py): 5 ms, since friction turns with every joint's reversal (20 ms
#: let scene 27 of seed 0 come 2.6 mm inside d_s; 5 ms, 0.4 mm).
DISTURBANCE_OBSERVER: Mapping[str, Value] = {"control.disturbance_observer": 0.005}
#: Its Coulomb level per joint, turning with the joint's velocity (5 ms), and the joint
#: position barrier made overdamped (k₀ = 4/s², k₁ = 8/s: poles −0.54 and −7.5/s, real for
#: any realized/commanded acceleration ≥ 0.25): the observer's lag adds b (T + h) to each
#: joint's inertia, which nearly doubles the wrist's (3.6e-3 kg·m² at 0.5 N·m·s/rad), and the
#: critically damped barrier (a double pole at −4/s) then overshoots the limit.
COULOMB_OBSERVER: Mapping[str, Value] = {"control.coulomb_observer": 0.005,
                                         "safety.position_k0": 4.0}

#: The measured acceleration error the joint limit rows hold against (control/safety/
#: acceleration_error.py): 20 ms, so that it follows a joint's slow creep against its
#: friction (at default+identified, without it a wrist joint ended 0.13 rad past its range
#: on scene 26 of the 200-scene campaign) and not each period's noise.
LIMIT_ERROR_TIME_CONSTANT_S = 0.02

PRESETS: dict[str, Preset] = {
    "safety": Preset(
        "The safety filter on, with its defaults (control/safety/: the clearance d_s kept "
        "from every obstacle as a hard row of a QP over the commanded acceleration).",
        {"safety.enabled": True}),
    "limits": Preset(
        "The filter the campaigns recommend: the arm's URDF joint speeds and positions as "
        "hard rows, the path speed the filter's to slow, stop or reverse, soft clearance "
        "gains (k0 = 25/s², k1 = 10/s: braking along the path starts early) and 10 s more "
        "run time for a slowed task to finish. The `+safety+limits` of the campaign's "
        "methods; the serving scenes use it.",
        {"safety.enabled": True, "safety.joint_limits": True, "trajectory.time_scaling": True,
         "trajectory.allowed_delay": ALLOWED_DELAY_S, "safety.k0": 25, "safety.k1": 10}),
    "real_arm": Preset(
        "The controller for an arm whose model is not exact (a payload, friction): the "
        "disturbance observer (5 ms) with its Coulomb level per joint (5 ms) and the "
        "joint position barrier made overdamped (position_k0 = 4/s²), the load at the "
        "tool estimated (0.2 s) so that the model holds its inertia, a robot-side margin "
        "Z_r of 2 mm on the clearance, the speed rows aiming at 0.90 of the URDF's "
        "speeds and the contact speed rows at 0.90 of each region's permissible speed, for "
        "the acceleration error the observer leaves, and the joint limit rows holding "
        "against that error as the filter measures it (20 ms). The controller half of "
        "the campaign's fault level `default+identified`; goes with `limits`.",
        {**DISTURBANCE_OBSERVER, **COULOMB_OBSERVER, "control.load_observer": 0.2,
         "safety.robot_margin": 0.002, "safety.speed_target": 0.9,
         "safety.pfl_speed_target": 0.9,
         "safety.limit_error_time_constant": LIMIT_ERROR_TIME_CONSTANT_S}),
}


def check_presets(names: Iterable[str], where: str) -> None:
    """ScenarioError (one line) for the first name that is no preset."""
    for name in names:
        if name not in PRESETS:
            raise ScenarioError(f"{where}: unknown preset {name!r} (known: "
                                f"{', '.join(PRESETS)})")


def preset_settings(*names: str) -> dict[str, Value]:
    """The settings of the presets `names`, a later one's over an earlier's."""
    check_presets(names, "presets")
    return {key: value for name in names for key, value in PRESETS[name].settings.items()}


def as_overrides(settings: Mapping[str, Value]) -> tuple[str, ...]:
    """`settings` as `--set` overrides, "key=value" with the value in YAML."""
    return tuple(f"{key}={_yaml_scalar(value)}" for key, value in settings.items())


def preset_overrides(*names: str) -> tuple[str, ...]:
    """The presets `names` as `--set` overrides."""
    return as_overrides(preset_settings(*names))


def preset_document(names: Iterable[str]) -> dict:
    """The presets `names` as a nested scenario document."""
    document: dict = {}
    for key, value in preset_settings(*names).items():
        *sections, leaf = key.split(".")
        node = document
        for section in sections:
            node = node.setdefault(section, {})
        node[leaf] = value
    return document


def presets_markdown() -> str:
    """Every preset, what it is for and exactly what it sets, as Markdown."""
    blocks = []
    for name, preset in PRESETS.items():
        rows = "\n".join(f"| `{key}` | `{_yaml_scalar(value)}` |"
                         for key, value in preset.settings.items())
        blocks.append(f"### `{name}`\n\n{preset.summary}\n\n| key | value |\n|---|---|\n{rows}\n")
    return "\n".join(blocks)


def _yaml_scalar(value: Value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)
