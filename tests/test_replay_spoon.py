"""The replay draws the tool as a spoon where a person is served, on the tool's body."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import Cylinder, Ellipsoid, Role
from pydrake.systems.framework import DiagramBuilder

from lwa4_drake.results.replay import register_spoon, replay_meshcat, write_replay
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.simulation.scene import add_scene
from lwa4_drake.simulation.simulate import simulate


def _spoon_paths(scenario) -> list[str]:
    tool = scenario.arm.plant.GetFrameByName(scenario.arm.tool_frame)
    frame = f"/drake/visualizer/{scenario.arm.name}/{tool.body().name()}"
    return [f"{frame}/spoon_handle", f"{frame}/spoon_bowl"]


def test_the_replay_of_a_serving_scene_has_the_spoon_and_the_benchmark_has_none(tmp_path):
    served = load_scenario("serve_still", ["duration=0.1", "trajectory.allowed_delay=0"])
    write_replay(simulate(served), served, tmp_path / "served.html")
    meshcat = replay_meshcat()
    assert all(meshcat.HasPath(path) for path in _spoon_paths(served))
    plain = load_scenario("benchmark", ["duration=0.1"])
    write_replay(simulate(plain), plain, tmp_path / "plain.html")
    assert not any(meshcat.HasPath(path) for path in _spoon_paths(plain))
    assert meshcat.HasPath(f"/drake/visualizer/{plain.arm.name}")  # the arm is drawn


@pytest.mark.parametrize("name", ["serve_still", "gen3_serve_still"])
def test_the_spoon_moves_with_the_tool_and_its_bowl_is_at_the_load_point(name):
    scenario = load_scenario(name)
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    handle, bowl = register_spoon(scene, scenario)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = scene.plant.GetMyContextFromRoot(context)
    inspector = scene.scene_graph.model_inspector()
    assert isinstance(inspector.GetShape(handle), Cylinder)
    assert isinstance(inspector.GetShape(bowl), Ellipsoid)
    for geometry in (handle, bowl):  # drawn only, never a distance the filter sees
        assert inspector.GetIllustrationProperties(geometry) is not None
        assert inspector.GetProximityProperties(geometry) is None
        assert geometry in inspector.GetGeometries(inspector.GetFrameId(geometry),
                                                   Role.kIllustration)
    tool = scene.plant.GetFrameByName(scenario.arm.tool_frame, scene.model)
    load_point = np.asarray(scenario.control.load_point)
    for q in (scenario.q0, scenario.q0 + 0.3):
        scene.plant.SetPositions(plant_context, q)
        query = scene.scene_graph.get_query_output_port().Eval(
            scene.scene_graph.GetMyContextFromRoot(context))
        bowl_point = scene.plant.CalcPointsPositions(plant_context, tool, load_point,
                                                     scene.plant.world_frame())[:, 0]
        np.testing.assert_allclose(query.GetPoseInWorld(bowl).translation(), bowl_point,
                                   atol=1e-12)
        tool_origin = tool.CalcPoseInWorld(plant_context).translation()
        np.testing.assert_allclose(query.GetPoseInWorld(handle).translation(),
                                   (tool_origin + bowl_point) / 2, atol=1e-12)
    assert inspector.GetShape(handle).length() == pytest.approx(np.linalg.norm(load_point))


def test_no_spoon_without_a_person():
    scenario = load_scenario("benchmark")
    scene = add_scene(DiagramBuilder(), scenario)
    assert register_spoon(scene, scenario) == []
