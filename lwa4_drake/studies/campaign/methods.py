"""Method presets: one table, a name -> the scenario `--set` overrides that make it.

Every preset but `paper_settings` runs the corrected law with full N (strict,
full), so the campaign compares objectives and not the paper law's coupling of
the self-motion into the task; `paper_settings` is exp_vm20 under the paper's
own law and gravity-only N, to show that cost. The gradient objectives'
gain k is matched to v_m = 20 on the initially nearest pair (AvoidanceSpec).
`drake_diffik` is Drake's differential IK with the URDF's joint speed limits
(DiffIkSpec defaults); `drake_diffik_unlimited` is the same QP without them.

SAFETY_VARIANTS adds "+safety" (the scenario preset `safety`: the safety filter on) to each
avoidance preset; LIMITS_VARIANTS "+safety+limits" (the presets `safety` and `limits`: the
filter with the joint limits as hard rows and the path speed scaled; simulation/scenario/
presets.py); "plan+safety+limits" follows a posture plan in place of the escape velocity
where one reaches the path's end.
A preset whose overrides the current Scenario rejects (a section this version
of the schema does not have) is left out of the default method list with a note.

PERSON_METHODS are the presets of the "person" and "adversarial" families
(campaign/person_scenes.py): `serve` is the shipped serving scene (its escape velocity,
v_m = 1, λ = 0.1 m, τ = 0.3 s; the filter with the joint limits, the scaled path, the slow
approach and power and force limiting); `serve_no_pfl` the same without power and force
limiting; `serve_unlimited` the first serving scene's filter (stiff gains, no joint limits,
the schedule held); `serve_none` no avoidance and no filter. The sphere presets' v_m = 20
belongs to the paper's λ = 1 m; DiffIK cannot see a moving person.
"""

from __future__ import annotations

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.simulation.scenario import load_scenario, scenario_from_document
from lwa4_drake.simulation.scenario.presets import preset_overrides
from lwa4_drake.studies.campaign.faults import level_overrides, split_method

CORRECTED_LAW = ("control.null_space=strict", "control.nonlinear_terms=full")
_EXPONENTIAL = ("avoidance.objective=exponential",)

BASE_METHODS: dict[str, tuple[str, ...]] = {
    "none": (*CORRECTED_LAW, "avoidance.escape_velocity=0"),
    "exp_vm5": (*CORRECTED_LAW, *_EXPONENTIAL, "avoidance.escape_velocity=5"),
    "exp_vm20": (*CORRECTED_LAW, *_EXPONENTIAL, "avoidance.escape_velocity=20"),
    "exp_lambda0.02": (*CORRECTED_LAW, *_EXPONENTIAL, "avoidance.escape_velocity=20",
                       "avoidance.decay_length=0.02"),
    "reciprocal": (*CORRECTED_LAW, "avoidance.objective=reciprocal",
                   "avoidance.escape_velocity=20"),
    "distance_sum": (*CORRECTED_LAW, "avoidance.objective=distance_sum",
                     "avoidance.escape_velocity=20"),
    "paper_settings": ("control.null_space=paper", "control.nonlinear_terms=gravity",
                       *_EXPONENTIAL, "avoidance.escape_velocity=20"),
    "drake_diffik": ("controller=drake_diffik",),
    "drake_diffik_unlimited": ("controller=drake_diffik", "diffik.joint_velocity_limits=false"),
}



def with_presets(base: str, *presets: str) -> tuple[str, ...]:
    """Method `base`'s overrides, then the scenario presets `presets`' ("BASE+P1+P2")."""
    return (*BASE_METHODS[base], *preset_overrides(*presets))


#: Avoidance presets that also run with the safety filter, as "<name>+safety".
SAFETY_BASES = ("exp_vm5", "exp_vm20", "exp_lambda0.02", "reciprocal", "distance_sum")
SAFETY_VARIANTS: dict[str, tuple[str, ...]] = {
    f"{name}+safety": with_presets(name, "safety") for name in SAFETY_BASES
}

#: The arm's real limits as hard filter rows, and the path speed the filter's to scale: soft
#: clearance gains, since braking along the path must start early (SPEC §10), and more run
#: time for a slowed task to finish (the scenario preset `limits`).
LIMITS_BASES = ("exp_vm20", "distance_sum", "none")
LIMITS_VARIANTS: dict[str, tuple[str, ...]] = {
    f"{name}+safety+limits": with_presets(name, "safety", "limits") for name in LIMITS_BASES
}
#: The same with a posture plan made before the run as the null space's objective, in place
#: of the escape velocity where the plan reaches the path's end, and exp_vm20's where it does
#: not: the limits presets' deadlocks between two spheres are local minima of the escape
#: velocity (simulation/posture_plan.py).
LIMITS_VARIANTS["plan+safety+limits"] = (*with_presets("exp_vm20", "safety", "limits"),
                                         "avoidance.posture_plan=true")
#: The same at v_m = 5, for an arm whose joints v_m = 20 drives past their speeds (the
#: Gen3: 2.3 times its limits in gen3_benchmark); by name only, not in the default list.
SLOW_ESCAPE_VARIANTS = {"exp_vm5+safety+limits": with_presets("exp_vm5", "safety", "limits")}

_SERVE = (*CORRECTED_LAW, *_EXPONENTIAL)
#: Everything that is a row of the filter, off (the serving scenes ship them on) ...
FILTER_ROWS_OFF = ("safety.joint_limits=false", "safety.pfl=false",
                   "trajectory.time_scaling=false", "trajectory.approach_speed=null")
#: ... and the filter itself.
FILTER_OFF = ("safety.enabled=false", *FILTER_ROWS_OFF)
PERSON_METHODS: dict[str, tuple[str, ...]] = {
    "serve": _SERVE,
    "serve_no_pfl": (*_SERVE, "safety.pfl=false"),
    "serve_unlimited": (*_SERVE, *FILTER_ROWS_OFF, "safety.k0=2500", "safety.k1=100"),
    "serve_none": (*CORRECTED_LAW, "avoidance.escape_velocity=0", *FILTER_OFF),
}

METHODS: dict[str, tuple[str, ...]] = {**BASE_METHODS, **SAFETY_VARIANTS, **LIMITS_VARIANTS,
                                       **SLOW_ESCAPE_VARIANTS, **PERSON_METHODS}
#: The presets each scene family runs by default (when they are supported).
FAMILY_METHODS = {"spheres": [*BASE_METHODS, *SAFETY_VARIANTS, *LIMITS_VARIANTS],
                  "person": [*PERSON_METHODS], "adversarial": [*PERSON_METHODS]}


def method_overrides(name: str) -> tuple[str, ...]:
    """The overrides of preset `name`, or of "PRESET@LEVEL": the preset's, then the fault
    level's (campaign/faults.py)."""
    preset, level = split_method(name)
    if preset not in METHODS:
        raise ScenarioError(f"--methods: unknown method {preset!r} (known: {', '.join(METHODS)})")
    return (*METHODS[preset], *level_overrides(level))


def unsupported_reason(name: str, family: str = "spheres") -> str | None:
    """Why the current Scenario rejects preset `name`'s overrides on a scene of `family` (None:
    it accepts them)."""
    try:
        if family == "spheres":
            scenario_from_document({}, f"method {name}", list(method_overrides(name)))
        else:  # the person families' scenes are the serving scene's, moved and resized
            load_scenario("serve_still", list(method_overrides(name)))
    except ScenarioError as error:
        return str(error)
    return None


def default_methods(family: str = "spheres") -> tuple[list[str], dict[str, str]]:
    """(every preset of `family` the current Scenario supports, {skipped preset: why})."""
    reasons = {name: unsupported_reason(name, family) for name in FAMILY_METHODS[family]}
    return ([name for name, why in reasons.items() if why is None],
            {name: why for name, why in reasons.items() if why is not None})


def check_methods(names: list[str], family: str = "spheres") -> None:
    """Raise ScenarioError (one line) for an unknown or unsupported preset."""
    for name in names:
        method_overrides(name)  # an unknown preset or level raises
        why = unsupported_reason(name, family)
        if why is not None:
            raise ScenarioError(f"--methods: {name} is not supported here: {why}")
