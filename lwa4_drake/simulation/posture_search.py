"""Postures of the scenario's arm among its sphere obstacles: the tip at a point, every joint
inside its position range and every (link, sphere) pair at least a clearance apart (exact
capsule distances from Drake's query, their gradients J_cᵀû from the critical points),
found by SLSQP from a seed. Used by the static IK check (studies/path_feasibility.py), the
posture plan (simulation/posture_plan.py) and the posture graph (simulation/posture_graph.py).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from scipy.optimize import minimize

from lwa4_drake.geometry.critical_points import (
    DistanceModel,
    PairQuery,
    PairTable,
    compute_critical_points,
)
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.robot.limits import joint_limits
from lwa4_drake.simulation.scenario import Scenario
from lwa4_drake.simulation.scene import add_scene

#: A posture counts when its tip is this close to the point (m) and its pairs this close to
#: d_s at worst (m).
TIP_TOLERANCE_M = 1e-4
CLEARANCE_TOLERANCE_M = 1e-4


class PostureSearch:
    """Postures of the scenario's arm among its sphere obstacles."""

    def __init__(self, scenario: Scenario) -> None:
        builder = DiagramBuilder()
        scene = add_scene(builder, scenario)
        self.plant, diagram = scene.plant, builder.Build()
        self.context = diagram.CreateDefaultContext()
        self.plant_context = self.plant.GetMyContextFromRoot(self.context)
        self.query_port = scene.scene_graph.get_query_output_port()
        self.scene_graph_context = scene.scene_graph.GetMyContextFromRoot(self.context)
        self.table = PairTable.all_pairs([scene.capsules[k] for k in scenario.avoidance.links],
                                         scene.obstacles)
        self.query = PairQuery(self.table)
        self.chain = ChainKinematics(self.plant, self.plant.GetFrameByName(
            scene.robot.tool_frame, scene.model))
        limits = joint_limits(self.plant)
        self.lower, self.upper = limits.position_lower, limits.position_upper
        #: The ranges random seeds are drawn in: the joint ranges, [−π, π] for a continuous
        #: joint.
        self.seed_lower = np.where(np.isfinite(self.lower), self.lower, -np.pi)
        self.seed_upper = np.where(np.isfinite(self.upper), self.upper, np.pi)
        self.joint_speeds = limits.velocity
        self.clearance = scenario.safety.clearance
        self._last: tuple[bytes | None, tuple] = (None, ())

    def _at(self, q: np.ndarray):
        """(kinematics, critical points) at q, computed once for the four callbacks that
        SLSQP makes at the same q."""
        key = q.tobytes()
        if self._last[0] != key:
            self.plant.SetPositions(self.plant_context, q)
            kinematics = self.chain(q, np.zeros(q.size))
            distance = self.query(self.query_port.Eval(self.scene_graph_context))
            self._last = key, (kinematics, compute_critical_points(
                self.table, distance, kinematics, DistanceModel.CAPSULE))
        return self._last[1]

    def margin(self, q: np.ndarray) -> float:
        """The clearance above d_s that q keeps (m; inf without pairs)."""
        if not self.table.num_pairs:
            return float("inf")
        return float(self._at(q)[1].capsule_distance.min() - self.clearance)

    def random_posture(self, rng: np.random.Generator) -> np.ndarray:
        """A seed drawn uniformly in seed_lower..seed_upper."""
        return rng.uniform(self.seed_lower, self.seed_upper)

    def tip_jacobian(self, q: np.ndarray) -> np.ndarray:
        """J (3 × n) of the tip at q."""
        return self._at(q)[0].J

    def posture(self, point: np.ndarray, seed: np.ndarray, clearance: float | None = None,
                weights: np.ndarray | None = None) -> np.ndarray | None:
        """A checked posture with the tip at `point` nearest `seed` in the metric
        Σ_j w_j (q_j − seed_j)² (w = 1 if `weights` is None), its pairs at least `clearance`
        apart (the scenario's d_s if None), or None."""
        required = self.clearance if clearance is None else clearance
        w = np.ones(seed.size) if weights is None else weights

        def tip_error(q):
            return self._at(q)[0].tip - point

        def tip_jacobian(q):
            return self._at(q)[0].J

        def clearance_left(q):
            return self._at(q)[1].capsule_distance - required

        def clearance_jacobian(q):
            return self._at(q)[1].JTu

        constraints = [{"type": "eq", "fun": tip_error, "jac": tip_jacobian}]
        if self.table.num_pairs:
            constraints.append({"type": "ineq", "fun": clearance_left, "jac": clearance_jacobian})
        result = minimize(lambda q: 0.5 * float((q - seed) @ (w * (q - seed))), seed,
                          jac=lambda q: w * (q - seed), bounds=list(zip(self.lower, self.upper)),
                          constraints=constraints, method="SLSQP",
                          options={"maxiter": 200, "ftol": 1e-10})
        q = np.clip(result.x, self.lower, self.upper)
        if not np.linalg.norm(tip_error(q)) <= TIP_TOLERANCE_M:  # NaN fails too
            return None
        if self.table.num_pairs and not clearance_left(q).min() >= -CLEARANCE_TOLERANCE_M:
            return None
        return q
