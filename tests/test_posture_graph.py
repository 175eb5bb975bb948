"""The posture graph (simulation/posture_graph.py): a passage where the greedy chain stops, a
block where a wall stands across the path, every edge held to d_s by Drake's own query, and
the campaign verdict's denser graph finding a passage the planner's misses."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from lwa4_drake.control.objective.guide import PosturePlan
from lwa4_drake.simulation import posture_graph
from lwa4_drake.simulation.diagram import line_displacement
from lwa4_drake.simulation.posture_graph import (
    GRAPH_SEEDS,
    LAYERS,
    MAX_STEP_RAD,
    GraphSearch,
    PostureGraph,
    graph_plan,
)
from lwa4_drake.simulation.posture_plan import plan_postures
from lwa4_drake.simulation.posture_search import PostureSearch
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.simulation.scene import add_scene
from lwa4_drake.studies.campaign.methods import method_overrides
from lwa4_drake.studies.campaign.scenes import write_scene
from lwa4_drake.studies.path_feasibility import path_passage

#: Scene 27 of the 200-scene campaign (seed 0): the greedy chain stops at a pinch before the
#: path's end (at 0.25 of 0.46 m), though a posture keeps d_s at every point; q0's piece of
#: the self-motion ends there, so the graph's chain reconfigures.
DEADLOCK_SCENE = 27


@pytest.fixture(scope="module")
def deadlock(tmp_path_factory):
    scenario = load_scenario(write_scene(0, DEADLOCK_SCENE, tmp_path_factory.mktemp("scene")))
    search = PostureSearch(scenario)
    tip0 = search.chain(scenario.q0, np.zeros(scenario.q0.size)).tip
    displacement = line_displacement(scenario, tip0)
    graph = PostureGraph(scenario, search)
    return scenario, search, tip0, displacement, graph, graph.search_path(tip0, displacement)


def test_the_graph_finds_the_passage_where_the_greedy_chain_stops(deadlock):
    scenario, search, tip0, displacement, _, found = deadlock
    assert not plan_postures(scenario, tip0, displacement, search).complete
    assert found.passage and found.last_layer == found.layers and found.walk_steps > 0
    plan, length = found.plan, float(np.linalg.norm(displacement))
    assert plan.arc[0] == 0.0 and plan.arc[-1] == pytest.approx(length)
    assert np.all(np.diff(plan.arc) > 0.0)
    assert np.array_equal(plan.postures[0], scenario.q0)
    assert np.abs(np.diff(plan.postures, axis=0)).max() <= MAX_STEP_RAD
    unit, step = displacement / length, length / LAYERS
    for s, q in zip(plan.arc, plan.postures, strict=True):
        # every posture: the tip on the line at its layer's point (a self-motion's postures
        # keep their layer's point while their arc moves on by less than half a step), in
        # range, d_s kept
        tip = search.chain(q, np.zeros(q.size)).tip - tip0
        assert np.linalg.norm(tip - (tip @ unit) * unit) < 1e-3
        assert abs(tip @ unit - s) <= 0.5 * step + 1e-3
        assert np.all(q >= search.lower) and np.all(q <= search.upper)
        assert search.margin(q) >= -1e-4


def test_every_edge_keeps_d_s_at_its_resolution_by_drakes_own_query(deadlock):
    """Each posture an edge check visits, asked again of a scene graph of its own: the
    signed distance of every avoided link's capsule to every sphere (robot-obstacle pairs
    only) is at least d_s."""
    scenario, _, _, _, graph, found = deadlock
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = scene.plant.GetMyContextFromRoot(context)
    graph_context = scene.scene_graph.GetMyContextFromRoot(context)
    avoided = {scene.capsules[k].geometry_id for k in scenario.avoidance.links}
    spheres = {o.geometry_id for o in scene.obstacles}
    visited = 0
    for a, b in zip(found.plan.postures[:-1], found.plan.postures[1:], strict=True):
        for q in graph.edge_postures(a, b):
            scene.plant.SetPositions(plant_context, q)
            query = scene.scene_graph.get_query_output_port().Eval(graph_context)
            distances = [pair.distance for pair in
                         query.ComputeSignedDistancePairwiseClosestPoints()
                         if {pair.id_A, pair.id_B} & avoided and {pair.id_A, pair.id_B} & spheres]
            assert len(distances) == len(avoided) * len(spheres)
            assert min(distances) >= scenario.safety.clearance - 1e-4
            visited += 1
    assert visited > len(found.plan.postures)  # postures between the nodes were checked


def test_a_wall_across_the_path_is_reported_as_a_block():
    """A wall of spheres across the benchmark's line, 0.2 m along it: no posture puts the
    tip there, so the graph ends in the layer before the wall and finds no passage (without
    the wall it finds one)."""
    free = load_scenario("benchmark", ["avoidance.links=[1, 2, 3, 4]"])
    search = PostureSearch(free)
    tip0 = search.chain(free.q0, np.zeros(free.q0.size)).tip
    direction = line_displacement(free, tip0)
    direction /= np.linalg.norm(direction)
    across = np.linalg.svd(direction[None, :])[2][1:]  # two unit vectors across the line
    centre = tip0 + 0.2 * direction
    spheres = [centre + u * across[0] + v * across[1]
               for u in np.arange(-0.3, 0.31, 0.06) for v in np.arange(-0.3, 0.31, 0.06)]
    walled = load_scenario("benchmark", ["avoidance.links=[1, 2, 3, 4]", "obstacles=[" + ", ".join(
        f"{{name: w{i}, position: [{p[0]}, {p[1]}, {p[2]}], radius: 0.04}}"
        for i, p in enumerate(spheres)) + "]"])
    assert PostureGraph(free).search_path(tip0, line_displacement(free, tip0)).passage
    found = PostureGraph(walled).search_path(tip0, line_displacement(walled, tip0))
    assert not found.passage
    assert found.plan.arc[-1] < 0.2 - 0.04 and found.postures_solved > found.layers


def test_the_verdicts_denser_graph_finds_a_passage_the_planners_misses(tmp_path):
    """Scene 52 of the 200-scene campaign (seed 0): the planner's graph (six postures a
    layer, four uniform seeds, three generators) reaches no chain to the path's end; the
    campaign's verdict (twelve, eight, six: studies/path_feasibility.py) finds one, through
    a self-motion."""
    scenario = load_scenario(write_scene(0, 52, tmp_path),
                             method_overrides("exp_vm20+safety+limits"))
    search = PostureSearch(scenario)
    tip0 = search.chain(scenario.q0, np.zeros(scenario.q0.size)).tip
    assert not graph_plan(scenario, tip0, line_displacement(scenario, tip0), search).passage
    found = path_passage(scenario)
    assert found.passage and found.walk_steps > 0
    assert np.array_equal(found.plan.postures[0], scenario.q0)


def test_the_planner_takes_the_quickest_passage_of_its_generators(tmp_path):
    """Scene 53 of the 200-scene campaign (seed 0): the first chain the generators find takes
    over 13 s within the joint speeds, more than the run allows, and another under 9 s. The
    planner's graph keeps the quickest passage of its generators, the verdict the first."""
    scenario = load_scenario(write_scene(0, 53, tmp_path), method_overrides("plan+safety+limits"))
    search = PostureSearch(scenario)
    tip0 = search.chain(scenario.q0, np.zeros(scenario.q0.size)).tip
    displacement = line_displacement(scenario, tip0)
    first = graph_plan(scenario, tip0, displacement, search)
    quickest = graph_plan(scenario, tip0, displacement, search, quickest=True)
    assert first.passage and first.seeds < GRAPH_SEEDS
    assert quickest.passage and quickest.seeds == GRAPH_SEEDS
    assert quickest.time < first.time - 2.0
    assert np.array_equal(quickest.plan.postures[0], scenario.q0)


@pytest.mark.parametrize("quickest, expected", [(False, (5.0, 1)), (True, (3.0, 4))])
def test_graph_plan_keeps_the_first_passage_or_the_quickest(monkeypatch, quickest, expected):
    """Generators whose graphs give a passage of 5 s, none, one of 3 s and one of 4 s: the
    first passage, or with `quickest` the 3 s one (not the last), each with the seeds tried;
    with no passage at all, the graph that reached furthest."""
    outcomes = [(True, 5.0, LAYERS), (False, 1.0, 7), (True, 3.0, LAYERS), (True, 4.0, LAYERS)]

    class Outcomes:
        def __init__(self, scenario, search, seed, nodes_per_layer, random_seeds):
            self.seed = seed

        def search_path(self, tip0, displacement):
            complete, time, last = outcomes[self.seed]
            plan = PosturePlan(np.zeros(2), np.zeros((2, 7)), np.zeros(2), complete)
            return GraphSearch(plan, last, LAYERS, time, 0, 1, 0, 0, 0)

    monkeypatch.setattr(posture_graph, "PostureGraph", Outcomes)
    found = graph_plan(None, np.zeros(3), np.ones(3), object(), 4, quickest=quickest)
    assert (found.time, found.seeds) == expected
    outcomes[:] = [(False, 1.0, 3), (False, 1.0, 9), (False, 1.0, 5)]
    found = graph_plan(None, np.zeros(3), np.ones(3), object(), 3, quickest=quickest)
    assert (found.passage, found.last_layer, found.seeds) == (False, 9, 3)
