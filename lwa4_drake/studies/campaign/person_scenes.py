"""Seeded random serving scenes: the seated person of `serve_still`, moving at random.

Scene i of seed S depends on (S, i) only (`numpy.random.default_rng([S, i])`),
as the sphere scenes do (campaign/scenes.py). From the shipped `serve_still`
(the bowl, the spoon's path to the mouth and back, the arm's start), in order:

1. The person: percentile uniform among p5, p50, p95; the seat moved by
   U(±SEAT_JITTER_M) in x and y; a `random` motion (person/motions.py) of seed
   drawn from the scene's generator, starting at U(MOTION_START_S) s, with part
   speeds up to U(MAX_SPEED_M_S) m/s (at most ISO 13855's 1.6 m/s).
2. The safety filter is off in the scene file (a method turns it on), with
   serve_still's clearances kept for it.
3. A draw is rejected when, at q0, a link is within START_CLEARANCE_M of a body
   part, or when the method-free run (no avoidance, no filter) with the person
   still does not bring the spoon within 2 mm of the mouth: the scene's task
   must be feasible for the arm alone.
"""

from __future__ import annotations

import copy

import numpy as np

from lwa4_drake.common.yaml_input import load_yaml_file
from lwa4_drake.person.anthropometry import Percentile
from lwa4_drake.results.metrics import SPOON_TOLERANCE_M, spoon_metrics
from lwa4_drake.simulation.scenario import resolve, scenario_from_document
from lwa4_drake.simulation.simulate import simulate

BASE_SCENE = "serve_still"
SEAT_JITTER_M = 0.03
MOTION_START_S = (0.5, 5.0)
MAX_SPEED_M_S = (0.5, 1.6)
START_CLEARANCE_M = 0.04
MAX_DRAWS = 50


def person_scene_document(seed: int, index: int, name: str) -> dict:
    """Scene `index` of `seed` (rules 1-3 of the module docstring) as a scenario document."""
    rng = np.random.default_rng([seed, index])
    for _ in range(MAX_DRAWS):
        document = load_yaml_file(resolve(BASE_SCENE))
        document.update(name=name, description=f"campaign person scene {index} of seed {seed} "
                                               "(lwa4_drake.studies.campaign.person_scenes)")
        person = document["person"]
        person["percentile"] = str(rng.choice([p.value for p in Percentile]))
        person["seat_position"] = [float(x) for x in np.asarray(person["seat_position"])
                                   + rng.uniform(-SEAT_JITTER_M, SEAT_JITTER_M, 3)
                                   * np.array([1.0, 1.0, 0.0])]
        person.update(motion="random", seed=int(rng.integers(2**31)),
                      motion_start=round(float(rng.uniform(*MOTION_START_S)), 3),
                      max_speed=round(float(rng.uniform(*MAX_SPEED_M_S)), 3))
        document["safety"]["enabled"] = False
        if _feasible(document):
            return document
    raise RuntimeError("no person placement that leaves the arm's task feasible")


def _feasible(document: dict) -> bool:
    """Rule 3: clear of the body at the start, and the spoon reaches a still person's mouth."""
    free = simulate(scenario_from_document(  # (the overrides are applied to the document)
        copy.deepcopy(document), "person scene",
        ["person.motion=still", "avoidance.escape_velocity=0"]))
    moving = free.body_part_pairs
    if free.status != "ok" or free.capsule_distances[0, moving].min() < START_CLEARANCE_M:
        return False
    spoon = spoon_metrics(free, [], free.capsule_distances[:, moving], 0.0)
    return spoon.get("max_error_during_wait_m", np.inf) <= SPOON_TOLERANCE_M
