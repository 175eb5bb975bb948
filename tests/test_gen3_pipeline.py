"""The Kinova Gen3 through the package's own kinematics: a scenario's `robot:`
builds its scene, and the compiled chain (J, J̇q̇) and critical points (on capsules that
run across their bodies' origins) match Drake's to 1e-10 at random configurations; an
unknown robot or a malformed robot file is one ScenarioError line; the shipped
gen3_benchmark runs with the controller and the safety filter, and gen3_serve_still
serves the seated man."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.geometry.critical_points import (
    DistanceModel,
    PairQuery,
    PairTable,
    compute_critical_points,
)
from lwa4_drake.results.metrics import compute_metrics
from lwa4_drake.robot.description import shipped_robot_file
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.robot.lwa4 import joint_limits
from lwa4_drake.simulation.scenario import load_scenario, scenario_from_document
from lwa4_drake.simulation.scene import add_scene
from lwa4_drake.simulation.simulate import simulate

#: Spheres about the Gen3's workspace (name, centre, radius).
SPHERES = (("front", (0.45, 0.1, 0.45), 0.05), ("side", (0.0, 0.4, 0.6), 0.08),
           ("low", (0.3, -0.3, 0.15), 0.0))
#: Audit headline 1: at q0 this sphere (r 0.02 m) is 98.2 mm from half_arm_2_link's capsule, and a
#: capsule taken from the body's origin along +z puts the critical point 81 mm away.
AUDIT_SPHERE = ("audit", (0.25, 0.0, 0.55), 0.02)


class Gen3:
    """The Gen3's scene of a scenario with these spheres, its chain and pair table."""

    def __init__(self, spheres) -> None:
        self.scenario = scenario_from_document({"robot": "kinova_gen3", "obstacles": [
            {"name": n, "position": list(c), "radius": r} for n, c, r in spheres]}, "gen3")
        builder = DiagramBuilder()
        scene = add_scene(builder, self.scenario)
        self.scene, self.plant = scene, scene.plant
        self.diagram = builder.Build()
        self.chain = ChainKinematics(self.plant, self.plant.GetFrameByName(
            scene.robot.tool_frame, scene.model))
        self.table = PairTable.all_pairs(list(scene.capsules.values()), scene.obstacles)
        self.pair_query = PairQuery(self.table)

    def at(self, q, qdot):
        """(plant context, SceneGraph query, kinematics, critical points) at [q; q̇]."""
        root = self.diagram.CreateDefaultContext()
        plant_context = self.plant.GetMyContextFromRoot(root)
        self.plant.SetPositions(plant_context, q)
        self.plant.SetVelocities(plant_context, qdot)
        query = self.scene.scene_graph.get_query_output_port().Eval(
            self.scene.scene_graph.GetMyContextFromRoot(root))
        kinematics = self.chain(q, qdot)
        points = compute_critical_points(self.table, self.pair_query(query), kinematics,
                                         DistanceModel.CAPSULE)
        return plant_context, query, kinematics, points


@pytest.fixture(scope="module")
def gen3() -> Gen3:
    return Gen3(SPHERES)


def random_q(rng, plant) -> np.ndarray:
    """A configuration inside the limits, the continuous joints in [−π, π]."""
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    return rng.uniform(np.where(np.isfinite(lower), lower, -np.pi),
                       np.where(np.isfinite(upper), upper, np.pi))


def drake_witnesses(gen3: Gen3, query) -> dict[int, tuple]:
    """Per pair: (distance, the witness point on the link capsule (world), n̂ towards it)."""
    found = {}
    for pair in query.ComputeSignedDistancePairwiseClosestPoints(np.inf):
        k, robot_is_A = gen3.table.lookup[(pair.id_A.get_value(), pair.id_B.get_value())]
        link, point = (pair.id_A, pair.p_ACa) if robot_is_A else (pair.id_B, pair.p_BCb)
        normal = pair.nhat_BA_W if robot_is_A else -pair.nhat_BA_W
        found[k] = (pair.distance, query.GetPoseInWorld(link) @ point, normal)
    return found


def test_the_robot_key_builds_the_gen3_with_its_own_capsules(gen3):
    assert gen3.plant.num_positions() == 7 and gen3.scene.robot.name == "kinova_gen3"
    assert [c.name for c in gen3.table.links] == ["shoulder", "upper_arm", "forearm", "wrist"]
    assert [c.joint_count for c in gen3.table.links] == [1, 3, 5, 7]
    assert gen3.table.keys[:3] == ["shoulder/front", "shoulder/side", "shoulder/low"]
    upper_arm = gen3.table.links[1]
    assert (upper_arm.z0, upper_arm.z1, upper_arm.radius) == pytest.approx(
        (-0.21038, 0.21038, 0.055), abs=1e-15)
    np.testing.assert_allclose(gen3.scenario.q0, np.radians(gen3.scene.robot.description.q0_deg))


def test_the_compiled_J_and_Jdot_qdot_are_drakes(gen3, rng):
    plant, world = gen3.plant, gen3.plant.world_frame()
    tool = plant.GetFrameByName(gen3.scene.robot.tool_frame, gen3.scene.model)
    for _ in range(30):
        q, qdot = random_q(rng, plant), rng.normal(size=7)
        plant_context, _, kinematics, _ = gen3.at(q, qdot)
        np.testing.assert_allclose(kinematics.tip, tool.CalcPoseInWorld(
            plant_context).translation(), atol=1e-10, rtol=0)
        J = plant.CalcJacobianTranslationalVelocity(plant_context, JacobianWrtVariable.kV,
                                                    tool, np.zeros(3), world, world)
        np.testing.assert_allclose(kinematics.J, J, atol=1e-10, rtol=0)
        bias = plant.CalcBiasTranslationalAcceleration(
            plant_context, JacobianWrtVariable.kV, tool, np.zeros(3), world, world).ravel()
        np.testing.assert_allclose(kinematics.J_dot @ qdot, bias, atol=1e-10, rtol=0)


def test_the_critical_points_are_drakes_witness_points(gen3, rng):
    """On every pair: Drake's distance, its witness point on the link's capsule (the kernel's
    c − r û), its normal (û), and J_cᵀû from Drake's Jacobian of the critical point."""
    plant, world = gen3.plant, gen3.plant.world_frame()
    for _ in range(30):
        q, qdot = random_q(rng, plant), rng.normal(size=7)
        plant_context, query, _, points = gen3.at(q, qdot)
        witnesses = drake_witnesses(gen3, query)
        assert sorted(witnesses) == list(range(gen3.table.num_pairs))
        for k, (distance, witness, normal) in witnesses.items():
            link = gen3.table.links[gen3.table.link_of_pair[k]]
            assert points.distance[k] == distance
            np.testing.assert_allclose(points.surface_point[k], witness, atol=1e-10, rtol=0)
            np.testing.assert_allclose(points.direction[k], normal, atol=1e-10, rtol=0)
            body = plant.GetBodyByName(gen3.scene.robot.links[link.number - 1].body)
            critical = points.surface_point[k] + link.radius * points.direction[k]
            p_B = body.EvalPoseInWorld(plant_context).inverse() @ critical
            J_c = plant.CalcJacobianTranslationalVelocity(plant_context, JacobianWrtVariable.kV,
                                                          body.body_frame(), p_B, world, world)
            np.testing.assert_allclose(points.JTu[k], J_c.T @ points.direction[k], atol=1e-10,
                                       rtol=0)


def test_the_audits_81_mm_case_is_drakes_witness_point():
    """Audit headline 1: the Gen3 at q0, a sphere at (0.25, 0, 0.55) m, the upper arm's
    capsule across half_arm_2_link's origin: the kernel's point is Drake's witness point
    (the old convention, from the origin along +z, missed it by 81 mm)."""
    gen3 = Gen3((AUDIT_SPHERE,))
    q = gen3.scenario.q0
    plant_context, query, kinematics, points = gen3.at(q, np.zeros(7))
    k = gen3.table.keys.index("upper_arm/audit")
    distance, witness, normal = drake_witnesses(gen3, query)[k]
    assert distance * 1e3 == pytest.approx(98.2, abs=0.05)
    np.testing.assert_allclose(points.surface_point[k], witness, atol=1e-10, rtol=0)
    np.testing.assert_allclose(points.direction[k], normal, atol=1e-10, rtol=0)
    link = gen3.table.links[gen3.table.link_of_pair[k]]
    body = link.joint_count - 1
    a, e = kinematics.origins[body], link.length * kinematics.screws[body, :3]
    centre = np.array(AUDIT_SPHERE[1])
    s = np.clip((centre - a) @ e / (e @ e), 0.0, 1.0)
    old = a + s * e - link.radius * (a + s * e - centre) / np.linalg.norm(a + s * e - centre)
    assert np.linalg.norm(old - witness) * 1e3 == pytest.approx(81, abs=1)


@pytest.mark.parametrize("edit, message", [
    (lambda text: text.replace("tool_link: wrist\n", ""), "tool_link"),
    (lambda text: text.replace("body: half_arm_2_link", "body: no_such_link"),
     "no body 'no_such_link'"),
    (lambda text: text.replace("start: [0.0, 0.0, 0.21038]", "start: [0.01, 0.0, 0.21038]"),
     "along its body's z axis"),
], ids=["missing key", "unknown body", "capsule off the z axis"])
def test_a_malformed_robot_file_is_one_scenario_error_line(tmp_path, edit, message):
    original = shipped_robot_file("kinova_gen3")
    (tmp_path / "kinova_gen3.urdf").write_text((original.parent / "kinova_gen3.urdf").read_text())
    path = tmp_path / "broken.robot.yaml"
    path.write_text(edit(original.read_text()))
    with pytest.raises(ScenarioError, match=f"^mine.yaml: robot: .*{message}") as error:
        scenario_from_document({"robot": str(path)}, "mine.yaml")
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("robot", ["kuka_iiwa", "kinova_gen3.urdf", "/no/such.robot.yaml"])
def test_an_unknown_robot_is_one_scenario_error_line(robot):
    with pytest.raises(ScenarioError, match="robot: .* is neither a shipped robot "
                                            r"\(kinova_gen3, lwa4\)"):
        scenario_from_document({"robot": robot}, "mine.yaml")


def test_the_robot_sets_the_length_of_q0_and_the_links_that_may_be_avoided():
    with pytest.raises(ScenarioError, match="q0_deg: must have 7 entries, got 6"):
        scenario_from_document({"robot": "kinova_gen3", "q0_deg": [0.0] * 6}, "mine.yaml")
    with pytest.raises(ScenarioError, match=r"avoidance.links: .* among \[1, 2, 3, 4\]"):
        scenario_from_document({"robot": "kinova_gen3", "avoidance": {"links": [5]}}, "m.yaml")


def test_the_gen3_benchmark_runs_with_the_controller_and_the_filter():
    """The shipped gen3_benchmark: the task-space law and the safety filter with the arm's
    limits (four continuous joints) track the line, keep d_s and stay within the limits."""
    scenario = load_scenario("gen3_benchmark")
    assert (scenario.arm.name, scenario.safety.enabled, scenario.safety.joint_limits) == (
        "kinova_gen3", True, True)
    series = simulate(scenario)
    metrics = compute_metrics(series, scenario, joint_limits(scenario.arm.plant))
    assert metrics["status"] == "ok" and metrics["completed"]
    assert metrics["max_tracking_error_m"] < 2e-3
    assert metrics["min_capsule_distance_m"] >= scenario.safety.clearance - 1e-4
    assert metrics["within_limits"]
    assert np.linalg.norm(series.tip_position[-1] - series.tip_position[0]
                          - np.array(scenario.trajectory.displacement)) < 1e-3


def test_gen3_serve_still_delivers_the_bite_clear_of_the_person():
    """The Gen3 on the table serves the seated man with the filter: the bite is delivered,
    no link comes closer to a body part than its d_s − 1 mm (30 mm; 5 mm for the wrist
    against the head), within the arm's limits."""
    scenario = load_scenario("gen3_serve_still")
    assert scenario.arm.name == "kinova_gen3" and scenario.person.enabled
    series = simulate(scenario)
    metrics = compute_metrics(series, scenario, joint_limits(scenario.arm.plant))
    assert metrics["status"] == "ok" and metrics["person"]["serving"]["delivered"]
    assert metrics["min_clearance_margin_m"] >= -1e-3
    assert metrics["person"]["contact_monitor"]["contacts"] == 0
    assert metrics["within_limits"]
