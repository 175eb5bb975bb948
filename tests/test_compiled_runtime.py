"""The compiled runtime (control/compiled/) is the law the blocks compute: the same run to
rounding on every kind of scene, and a static sphere's closed-form distance is Drake's."""

from __future__ import annotations

import numpy as np
import pytest

from lwa4_drake.simulation.diagram import build_diagram
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.simulation.simulate import simulate

#: name -> (scenario, overrides): the benchmark; serve_lean with every filter row (clearance,
#: contact speed, joint limits, path); the same seen through the camera; with the observers and
#: the load estimate on an arm whose model is wrong; the Gen3; a posture plan followed; the
#: paper's line model seen through the camera; integral action.
SCENES = {
    "benchmark": ("benchmark", []),
    "serve_lean": ("serve_lean", []),
    "perceived": ("serve_lean", ["perception.enabled=true", "duration=5.0",
                                 "trajectory.allowed_delay=0.0"]),
    "observers": ("serve_lean", ["presets=[limits, real_arm]", "model_error.payload_mass=0.3",
                                 "model_error.friction=true", "duration=5.0",
                                 "trajectory.allowed_delay=0.0"]),
    "gen3": ("gen3_benchmark", []),
    "posture_plan": ("benchmark", ["safety.enabled=true", "trajectory.time_scaling=true",
                                   "avoidance.posture_plan=true", "control.null_space=strict"]),
    "line_model_seen": ("benchmark", ["avoidance.distance_model=line", "perception.enabled=true",
                                      "safety.enabled=true", "trajectory.time_scaling=true",
                                      "duration=1.0", "trajectory.allowed_delay=0.0"]),
    "integral": ("two_obstacles", ["control.gains.ki=100.0", "duration=2.0"]),
}


@pytest.mark.parametrize("case", sorted(SCENES))
def test_the_runtimes_run_the_same_law(case):
    name, overrides = SCENES[case]
    blocks, compiled = (simulate(load_scenario(name, [f"control.runtime={runtime}",
                                                      *overrides]))
                        for runtime in ("blocks", "compiled"))
    assert blocks.status == compiled.status == "ok", (blocks.message, compiled.message)
    assert blocks.q.shape == compiled.q.shape
    assert np.abs(blocks.q - compiled.q).max() <= 1e-12
    assert np.abs(blocks.torque - compiled.torque).max() <= 1e-9 * max(
        1.0, np.abs(blocks.torque).max())
    np.testing.assert_allclose(compiled.safety, blocks.safety, rtol=0, atol=1e-9)
    np.testing.assert_allclose(compiled.path, blocks.path, rtol=0, atol=1e-12)
    for field in ("g", "distances", "capsule_distances", "task_error", "perceived_distances",
                  "perception_margin"):  # what the control used, and what the logs judge
        if hasattr(blocks, field):
            np.testing.assert_allclose(getattr(compiled, field), getattr(blocks, field),
                                       rtol=0, atol=1e-9, err_msg=field)
    if case == "posture_plan":  # the plan reaches the end, so the runs followed it
        _, handles = build_diagram(load_scenario(name, overrides))
        assert handles.posture_plan is not None and handles.posture_plan.complete


def test_a_static_spheres_closed_form_distance_is_drakes():
    """The blocks ask SceneGraph for a static sphere's distance to a capsule; the compiled
    block computes it: the same to 1e-12 m at random postures, near and far."""
    rng = np.random.default_rng(4)
    built = {runtime: build_diagram(load_scenario("two_obstacles",
                                                  [f"control.runtime={runtime}"]))
             for runtime in ("blocks", "compiled")}
    contexts = {runtime: diagram.CreateDefaultContext()
                for runtime, (diagram, _) in built.items()}
    near = 0
    for _ in range(50):
        state = np.concatenate([rng.uniform(-2.0, 2.0, 7), rng.uniform(-1.0, 1.0, 7)])
        distances = {}
        for runtime, (_, handles) in built.items():
            root = contexts[runtime]
            handles.plant.SetPositionsAndVelocities(
                handles.plant.GetMyMutableContextFromRoot(root), state)
            distances[runtime] = handles.objective.result(
                handles.objective.GetMyContextFromRoot(root)).capsule_distance
        np.testing.assert_allclose(distances["compiled"], distances["blocks"], rtol=0,
                                   atol=1e-12)
        near += int((distances["blocks"] < 0.1).any())
    assert near >= 5  # some postures bring a link near a sphere
