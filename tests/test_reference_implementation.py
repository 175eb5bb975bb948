"""The optimised blocks against the straightforward reference, at random states, to 1e-10."""

from __future__ import annotations

import numpy as np
import pytest

from lwa4_drake.robot.lwa4 import TOOL_FRAME
from lwa4_drake.simulation.diagram import build_diagram, distance_weight
from lwa4_drake.simulation.scenario import scenario_from_document
from tests.reference_controller import reference_objective, reference_torque


@pytest.mark.parametrize("runtime", ["blocks", "compiled"])
@pytest.mark.parametrize("law", ["paper", "strict"])
@pytest.mark.parametrize("distance_model", ["capsule", "line"])
def test_fast_controller_matches_the_reference(law, distance_model, runtime, rng):
    scenario = scenario_from_document({
        "obstacles": [{"name": "a", "position": [0.05, -0.06, 0.6], "radius": 0.0},
                      {"name": "b", "position": [0.3, 0.2, 0.4], "radius": 0.05}],
        "trajectory": {"displacement": [-0.3, 0.1, 0.0]},
        "control": {"nonlinear_terms": "full", "null_space": law, "runtime": runtime},
        "avoidance": {"distance_model": distance_model, "escape_velocity": 7.0},
    }, "test")
    diagram, h = build_diagram(scenario)
    root = diagram.CreateDefaultContext()
    plant = h.plant
    plant_context = plant.GetMyContextFromRoot(root)
    objective_context = h.objective.GetMyContextFromRoot(root)
    h.objective.set_gain(objective_context, 7.0)
    controller_context = h.controller.GetMyContextFromRoot(root)
    trajectory_context = h.trajectory.GetMyContextFromRoot(root)
    tool = plant.GetFrameByName(TOOL_FRAME)
    model = tool.model_instance()
    checked = 0
    while checked < 10:
        q = h.q0 + rng.uniform(-0.6, 0.6, 7)
        root.SetTime(rng.uniform(0.0, 2.0))
        plant.SetPositions(plant_context, q)
        plant.SetVelocities(plant_context, rng.normal(size=7))
        result = h.objective.result(objective_context)
        if np.any(result.distance < 5e-3):
            continue  # keep away from the floors and the fallback direction
        query_object = h.scene_graph.get_query_output_port().Eval(
            h.scene_graph.GetMyContextFromRoot(root))
        g, g_dot = reference_objective(plant, plant_context, model, query_object, h.pair_table,
                                       distance_model == "line", distance_weight(scenario), 7.0)
        np.testing.assert_allclose(result.g, g, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(result.g_dot, g_dot, rtol=1e-10, atol=1e-10)
        if h.controller.log(controller_context)["damping"] > 0:
            continue
        motion = h.trajectory.get_output_port().Eval(trajectory_context)
        x = (motion[:3], motion[3:6], motion[6:])
        tau = reference_torque(plant, plant_context, model, tool, *x, g, g_dot,
                               h.controller.settings, strict=law == "strict")
        np.testing.assert_allclose(h.controller.tick(controller_context).torque, tau, rtol=1e-10,
                                   atol=1e-10)
        checked += 1
