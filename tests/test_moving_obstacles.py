"""Moving capsule obstacles: Drake's distance, its rate and the CBF's ḧ against hand
geometry and finite differences (geometry/critical_points_kernels.py, SPEC §7)."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    Capsule,
    FramePoseVector,
    GeometryFrame,
    GeometryInstance,
    ProximityProperties,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from scipy.optimize import minimize

from lwa4_drake.control.objective.system import NullSpaceObjective
from lwa4_drake.control.objective.weights import DistanceWeight, Objective
from lwa4_drake.geometry.critical_points import (
    DistanceModel,
    Obstacle,
    PairQuery,
    PairTable,
)
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.robot.lwa4 import TOOL_FRAME
from lwa4_drake.simulation.scenario import Scenario
from lwa4_drake.simulation.scene import populate_scene

RADIUS, LENGTH = 0.05, 0.2


class Slider(LeafSystem):
    """A capsule whose axis start moves as p0 + v t + ½ a t², turning about `spin_axis` at
    a constant rate: a rigid body part with a known motion."""

    def __init__(self, scene_graph, start, axis, velocity, acceleration, spin_rate=0.0):
        super().__init__()
        self.start, self.axis = np.asarray(start, float), np.asarray(axis, float)
        self.velocity, self.acceleration = np.asarray(velocity, float), np.asarray(acceleration,
                                                                                    float)
        self.spin = spin_rate
        self.source_id = scene_graph.RegisterSource("slider")
        self.frame = scene_graph.RegisterFrame(self.source_id, GeometryFrame("slider"))
        instance = GeometryInstance(RigidTransform(), Capsule(RADIUS, LENGTH), "slider")
        instance.set_proximity_properties(ProximityProperties())
        geometry_id = scene_graph.RegisterGeometry(self.source_id, self.frame, instance)
        unknown = np.full(3, np.nan)
        self.obstacle = Obstacle("slider", unknown, unknown, RADIUS, geometry_id, True)
        self.DeclareAbstractOutputPort("geometry_pose",
                                       lambda: AbstractValue.Make(FramePoseVector()), self._pose)
        self.DeclareVectorOutputPort("body_motion", 18, self._motion)

    def segment(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(start, end) at t: the end turns about z through the start."""
        b = self.start + self.velocity * t + 0.5 * self.acceleration * t * t
        angle = self.spin * t
        Rz = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0],
                       [0, 0, 1]])
        return b, b + LENGTH * Rz @ self.axis

    def _pose(self, context, output) -> None:
        b, end = self.segment(context.get_time())
        z = (end - b) / LENGTH
        x = np.cross([0.3, 0.5, 0.8], z)
        x /= np.linalg.norm(x)
        R = RotationMatrix(np.column_stack([x, np.cross(z, x), z]))
        poses = output.get_mutable_value()
        poses.clear()
        poses.set_value(self.frame, RigidTransform(R, (b + end) / 2))

    def _motion(self, context, output) -> None:
        t = context.get_time()
        b, end = self.segment(t)
        w = np.array([0.0, 0.0, self.spin])
        v_b = self.velocity + self.acceleration * t
        arm = end - b
        v_end = v_b + np.cross(w, arm)
        a_end = self.acceleration + np.cross(w, np.cross(w, arm))
        output.SetFromVector(np.concatenate([b, end, v_b, v_end, self.acceleration, a_end]))


def build(slider_args, links=(2,)):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    slider = builder.AddSystem(Slider(scene_graph, *slider_args))
    builder.Connect(slider.GetOutputPort("geometry_pose"),
                    scene_graph.get_source_pose_port(slider.source_id))
    scene = populate_scene(plant, scene_graph, Scenario(), plant_owns_geometry=False,
                           moving=[slider.obstacle])
    chain = ChainKinematics(plant, plant.GetFrameByName(TOOL_FRAME, scene.model))
    table = PairTable.all_pairs([scene.capsules[k] for k in links], scene.obstacles)
    block = builder.AddSystem(NullSpaceObjective(
        chain, table, DistanceWeight(Objective.EXPONENTIAL, 1.0, 1e-3), DistanceModel.CAPSULE,
        1.0, with_clearance=True))
    builder.Connect(plant.get_state_output_port(scene.model), block.state_port)
    builder.Connect(scene_graph.get_query_output_port(), block.query_port)
    builder.Connect(slider.GetOutputPort("body_motion"), block.motion_port)
    diagram = builder.Build()
    return diagram, plant, block, slider, chain


def evaluate(rig, t, q, qdot):
    """(objective result, clearance vector) at time t and state (q, q̇)."""
    diagram, plant, block, _, _ = rig
    root = diagram.CreateDefaultContext()
    root.SetTime(t)
    plant.SetPositionsAndVelocities(plant.GetMyContextFromRoot(root), np.concatenate([q, qdot]))
    context = block.GetMyContextFromRoot(root)
    return block.result(context), block.GetOutputPort("clearance").Eval(context)


def test_distance_and_rate_of_a_capsule_closing_in_match_hand_geometry():
    """Arm upright (q = 0, link 2 vertical), a horizontal capsule at a known gap from it,
    closing at v: d is the gap, ḋ = −v, the approach speed û·v_o = v."""
    rig0 = build(([0.0, 0.0, 0.0], [0, 1, 0], [0, 0, 0], [0, 0, 0]))
    kin = rig0[4](np.zeros(7), np.zeros(7))
    a = kin.origins[2]  # body arm_3_link: link 2's axis starts at its origin
    gap, v = 0.123, 0.4
    start = a + np.array([0.04 + RADIUS + gap, -LENGTH / 2, 0.15])
    rig = build((start, [0, 1, 0], [-v, 0, 0], [0, 0, 0]))
    result, clearance = evaluate(rig, 0.0, np.zeros(7), np.zeros(7))
    assert result.capsule_distance[0] == pytest.approx(gap, abs=1e-12)
    assert result.distance_rate[0] == pytest.approx(-v, abs=1e-12)
    assert result.obstacle_rate[0] == pytest.approx(v, abs=1e-12)
    np.testing.assert_allclose(result.direction[0], [-1, 0, 0], atol=1e-12)
    assert clearance[1] == pytest.approx(-v, abs=1e-12)  # ḣ of the filter's row
    later, _ = evaluate(rig, 0.1, np.zeros(7), np.zeros(7))
    assert later.capsule_distance[0] == pytest.approx(gap - 0.1 * v, abs=1e-12)


def segment_distance(a, e, b, f) -> float:
    """|closest points| of the segments a + s e, b + t f by bounded minimisation (to ~1e-13 m):
    independent of the kernel's closed form."""
    def squared(x):
        w = a + x[0] * e - b - x[1] * f
        return w @ w

    grid = np.linspace(0, 1, 21)
    start = min(((u, v) for u in grid for v in grid), key=squared)
    best = minimize(squared, start, bounds=[(0, 1), (0, 1)], method="L-BFGS-B",
                    options={"ftol": 1e-30, "gtol": 1e-14, "maxiter": 500})
    return float(np.sqrt(best.fun))


@pytest.mark.parametrize("case", ["skew_interior", "end_clamped", "spinning"])
def test_rates_match_finite_differences_with_both_moving(case):
    """ḋ and ḧ = J_cᵀn̂·q̈ + drift (the filter's rows) against central differences of the
    segments' distance along a joint-space parabola and the obstacle's motion; Drake's
    distance against the same geometry."""
    args = {
        "skew_interior": ([0.25, -0.1, 0.45], [0.2, 1.0, 0.3], [-0.3, 0.1, 0.05],
                          [0.5, -0.2, 0.3]),
        "end_clamped": ([0.22, 0.05, 0.42], [1.0, 0.2, 0.1], [-0.2, -0.1, 0.1],
                        [-0.4, 0.3, 0.0]),
        "spinning": ([0.24, -0.08, 0.40], [0.1, 1.0, 0.0], [-0.1, 0.05, 0.0],
                     [0.0, 0.0, 0.2], 1.5),
    }[case]
    args = (args[0], np.asarray(args[1]) / np.linalg.norm(args[1]), *args[2:])
    rig = build(args, links=(2, 3))
    rng = np.random.default_rng(5)
    q = np.radians([10, 35, -5, -60, 10, 20, 0]) + 0.05 * rng.normal(size=7)
    qdot, qddot = 0.3 * rng.normal(size=7), 0.5 * rng.normal(size=7)
    h = 1e-4

    chain, slider = rig[4], rig[3]

    def distance(t):
        """Each pair's capsule distance from the link axes and the slider's segment at t."""
        kin = chain(q + qdot * t + 0.5 * qddot * t * t, qdot)
        b, end = slider.segment(t)
        return np.array([segment_distance(kin.origins[body], length * kin.screws[body, :3], b,
                                          end - b) - 0.04 - RADIUS
                         for body, length in ((2, 0.328), (4, 0.317248))])

    result, clearance = evaluate(rig, 0.0, q, qdot)
    p, n = result.capsule_distance.size, 7
    JTu = clearance[2 * p:2 * p + p * n].reshape(p, n)
    drift = clearance[2 * p + p * n:3 * p + p * n]
    d_minus, d0, d_plus = distance(-h), distance(0.0), distance(h)
    assert np.all(d0 > 0.01), "the case must keep the capsules apart"
    np.testing.assert_allclose(result.capsule_distance, d0, atol=1e-10)
    np.testing.assert_allclose(result.distance_rate, (d_plus - d_minus) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(JTu @ qddot + drift, (d_plus - 2 * d0 + d_minus) / h**2,
                               atol=2e-3)


def test_drakes_capsule_distance_is_approximate_and_ours_exact():
    """Why the kernel has its own closed form for capsule obstacles (the FD test holds it to an
    independent minimiser to 1e-10 m): Drake's capsule–capsule distance (FCL's GJK) is off by
    0.2 mm at 0.18 m and 0.7 mm at 0.37 m on this pose, within 0.2 % but not exact; a tick
    does not ask for it."""
    rig = build(([0.24, -0.08, 0.40], [0.1, 1.0, 0.0], [-0.1, 0.05, 0.0], [0.0, 0.0, 0.2], 1.5),
                links=(2, 3))
    diagram, plant, block, slider, chain = rig
    q = np.radians([10, 35, -5, -60, 10, 20, 0])
    root = diagram.CreateDefaultContext()
    plant.SetPositions(plant.GetMyContextFromRoot(root), q)
    query = block.query_port.Eval(block.GetMyContextFromRoot(root))
    drake = np.zeros(block.table.num_pairs)
    for pair in query.ComputeSignedDistancePairwiseClosestPoints(np.inf):
        entry = block.table.lookup.get((pair.id_A.get_value(), pair.id_B.get_value()))
        if entry is not None:
            drake[entry[0]] = pair.distance
    assert np.isnan(PairQuery(block.table)(query)).all()  # not asked for in a tick
    result, _ = evaluate(rig, 0.0, q, np.zeros(7))
    np.testing.assert_allclose(drake, result.capsule_distance, rtol=2e-3)
