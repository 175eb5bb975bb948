"""Seeded serving scenes: the seated person of `serve_still`, eating (the "person" family)
or moving at random (the "adversarial" family).

Scene i of seed S depends on (S, i) only (`numpy.random.default_rng([S, i])`),
as the sphere scenes do (campaign/scenes.py). From the robot's shipped serving scene
(SERVING_SCENES: `serve_still` for the LWA4, `gen3_serve_still` for the Gen3)
(the bowl, the spoon's path to the mouth and back, the arm's start, the filter with the
limits, the scaled path and power and force limiting), in order:

1. The person: percentile uniform among p5, p50, p95; the seat moved by
   U(±SEAT_JITTER_M) in x and y; a motion (person/motions.py) of seed drawn from the
   scene's generator, starting at U(MOTION_START_S) s: for "person" a `meal` (one to three
   everyday motions of a meal at their published speeds, under the default 1 m/s bound),
   for "adversarial" a `random` one with part speeds up to U(MAX_SPEED_M_S) m/s (at most
   ISO 13855's 1.6 m/s; its camera's margins then assume each part's bound in the
   random motion, not in the everyday ones).
2. The scene file keeps that scene's controller and filter; a method changes them.
   For "person" he also takes the bite (person.take_bite) once the spoon has held its
   standoff for U(BITE_DWELL_S) s with him at rest, leaning in over U(BITE_STROKE_S) s,
   holding for U(BITE_HOLD_S) s, withdrawing over U(BITE_STROKE_S) s, drawn from a
   generator of their own ([S, i, 1]); his meal's motions go on while the spoon comes, so
   the head may move while he waits, and pause while he takes the bite.
3. A draw is rejected when, at q0, a link is within START_CLEARANCE_M of a body
   part, or when the shipped serving run with the person still does not deliver the bite:
   the scene's task must be feasible for the arm alone.
"""

from __future__ import annotations

import copy

import numpy as np

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.common.yaml_input import load_yaml_file
from lwa4_drake.person.anthropometry import Percentile
from lwa4_drake.results.serving_metrics import serving_metrics
from lwa4_drake.simulation.scenario import resolve, scenario_from_document
from lwa4_drake.simulation.simulate import simulate

#: Each shipped robot's serving scene: its seat, posture and path to the mouth.
SERVING_SCENES = {"lwa4": "serve_still", "kinova_gen3": "gen3_serve_still"}
SEAT_JITTER_M = 0.03
MOTION_START_S = (0.5, 5.0)
MAX_SPEED_M_S = (0.5, 1.6)
START_CLEARANCE_M = 0.04
MAX_DRAWS = 50
#: The take_bite draws (s), our choices: the strokes no shorter than the default 1 s, which
#: keeps the lean's accelerations under 0.4 of each part's everyday bound
#: (person/motion_bounds.py).
BITE_DWELL_S = (0.3, 1.0)
BITE_STROKE_S = (1.0, 1.6)
BITE_HOLD_S = (0.4, 1.0)
#: The still person's run that judges rule 3 lasts this long (s): the unhindered bite comes
#: at about 5.3 s.
FEASIBILITY_RUN_S = 8.0


def serving_scene(robot_name: str) -> str:
    """The shipped serving scene of `robot_name` (ScenarioError, one line, if it has none)."""
    if robot_name not in SERVING_SCENES:
        raise ScenarioError(f"the person families need a shipped serving scene; the robot "
                            f"{robot_name!r} has none (robots with one: "
                            f"{', '.join(SERVING_SCENES)})")
    return SERVING_SCENES[robot_name]


def person_scene_document(seed: int, index: int, name: str, motion: str = "meal",
                          robot_name: str = "lwa4") -> dict:
    """Scene `index` of `seed` for `robot_name` (rules 1-3 of the module docstring) as a
    scenario document; `motion` "meal" (the person family) or "random" (the adversarial
    one)."""
    rng = np.random.default_rng([seed, index])
    # the bite's own generator: the placements and motions are those drawn without it
    bite_rng = np.random.default_rng([seed, index, 1])
    bite = {name: round(float(bite_rng.uniform(*span)), 3) for name, span in (
        ("dwell", BITE_DWELL_S), ("lean_in", BITE_STROKE_S), ("hold", BITE_HOLD_S),
        ("withdraw", BITE_STROKE_S))}
    base = serving_scene(robot_name)
    for _ in range(MAX_DRAWS):
        document = load_yaml_file(resolve(base))
        document.update(name=name, description=f"campaign person scene {index} of seed {seed} "
                                               "(lwa4_drake.studies.campaign.person_scenes)")
        person = document["person"]
        person["percentile"] = str(rng.choice([p.value for p in Percentile]))
        person["seat_position"] = [float(x) for x in np.asarray(person["seat_position"])
                                   + rng.uniform(-SEAT_JITTER_M, SEAT_JITTER_M, 3)
                                   * np.array([1.0, 1.0, 0.0])]
        person.update(motion=motion, seed=int(rng.integers(2**31)),
                      motion_start=round(float(rng.uniform(*MOTION_START_S)), 3))
        speed = round(float(rng.uniform(*MAX_SPEED_M_S)), 3)  # drawn for both families, so
        if motion == "random":  # that they share every other draw
            person["max_speed"] = speed
            # a camera's margins assume each part's accelerations in the random motion, not
            # in the everyday ones (person/motion_bounds.py)
            document.setdefault("perception", {})["part_bounds"] = "random"
        if motion == "meal":
            person["take_bite"] = {"enabled": True, **bite}
        if _feasible(document):
            return document
    raise RuntimeError("no person placement that leaves the arm's task feasible")


def _feasible(document: dict) -> bool:
    """Rule 3: clear of the body at the start, and a still person is served."""
    scenario = scenario_from_document(  # (the overrides are applied to the document)
        copy.deepcopy(document), "person scene",
        ["person.motion=still", f"duration={FEASIBILITY_RUN_S}", "trajectory.allowed_delay=0"])
    served = simulate(scenario)
    moving = served.body_part_pairs
    if served.status != "ok" or served.capsule_distances[0, moving].min() < START_CLEARANCE_M:
        return False
    return serving_metrics(served, scenario, scenario.log_period)["delivered"]
