"""Whether a task's path is geometrically blocked: a static IK check along it, and the
posture graph's passage (`path_passage`).

At points along the path p(s), a posture is searched for with the tip at the point, every
joint inside its position range and every (link, sphere obstacle) pair at least d_s apart
(simulation/posture_search.py): SLSQP from the previous point's posture, then from random
postures (a continuous joint's drawn in [−π, π]). A path with a point where none is found is blocked: no controller, however it
times the path, passes there within the limits. It is a numerical search, so "none found"
is evidence, not proof; "found" is a proof (the posture is checked).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lwa4_drake.simulation.diagram import line_displacement
from lwa4_drake.simulation.posture_graph import GraphSearch, graph_plan
from lwa4_drake.simulation.posture_search import PostureSearch
from lwa4_drake.simulation.scenario import Scenario


#: The verdict's second graph: postures a layer, uniform seeds of a short layer and random
#: generators. Denser than a run's planner, which keeps posture_graph's defaults (6, 4, 3)
#: for its planning time at the run's start: those missed the passages of the 200-scene
#: campaign's scenes 52 and 72, which these find (self-motions of 15 and 19 steps).
VERDICT_NODES_PER_LAYER = 12
VERDICT_RANDOM_SEEDS = 8
VERDICT_GRAPH_SEEDS = 6


@dataclass(frozen=True)
class Feasibility:
    """The check's verdict: blocked, and where (the first arc length with no posture)."""

    blocked: bool
    first_blocked_s: float | None
    points: int


def path_feasibility(scenario: Scenario, points: int = 25, restarts: int = 10,
                     seed: int = 0) -> Feasibility:
    """The static IK check along the scenario's line (the way out; the way back is the
    same points), from q0."""
    search = PostureSearch(scenario)
    rng = np.random.default_rng(seed)
    q = scenario.q0
    start = search.chain(q, np.zeros(q.size)).tip
    displacement = line_displacement(scenario, start)
    length = float(np.linalg.norm(displacement))
    for s in np.linspace(0.0, length, points):
        point = start + (s / length if length else 0.0) * displacement
        found = search.posture(point, q)
        for _ in range(restarts if found is None else 0):
            found = search.posture(point, search.random_posture(rng))
            if found is not None:
                break
        if found is None:
            return Feasibility(True, float(s), points)
        q = found
    return Feasibility(False, None, points)


def path_passage(scenario: Scenario) -> GraphSearch:
    """The posture graph along the scenario's line (the way out), from q0 (simulation/
    posture_graph.py): a run's planner's, and where it finds no chain a denser one
    (VERDICT_*), whose evidence is then reported. A chain found by either proves a passage
    (the denser graph's draws are others: it is no superset of the sparser one's)."""
    search = PostureSearch(scenario)
    tip0 = search.chain(scenario.q0, np.zeros(scenario.q0.size)).tip
    displacement = line_displacement(scenario, tip0)
    found = graph_plan(scenario, tip0, displacement, search)
    return found if found.passage else graph_plan(
        scenario, tip0, displacement, search, VERDICT_GRAPH_SEEDS, VERDICT_NODES_PER_LAYER,
        VERDICT_RANDOM_SEEDS)
