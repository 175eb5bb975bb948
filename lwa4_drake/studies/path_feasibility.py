"""Whether a task's path is geometrically blocked: a static IK check along it (issue 19).

At points along the path p(s), a posture is searched for with the tip at the point, every
joint inside its position range and every (link, sphere obstacle) pair at least d_s apart
(exact capsule distances from Drake's query, their gradients J_cᵀû from the critical
points): SLSQP from the previous point's posture, then from random postures. A path with a
point where none is found is blocked: no controller, however it times the path, passes
there within the limits. It is a numerical search, so "none found" is evidence, not proof;
"found" is a proof (the posture is checked).
"""

from __future__ import annotations

from dataclasses import dataclass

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
from lwa4_drake.robot.lwa4 import TOOL_FRAME, joint_limits
from lwa4_drake.simulation.diagram import line_displacement
from lwa4_drake.simulation.scenario import Scenario
from lwa4_drake.simulation.scene import add_scene

#: A posture counts when its tip is this close to the point (m) and its pairs this close to
#: d_s at worst (m).
TIP_TOLERANCE_M = 1e-4
CLEARANCE_TOLERANCE_M = 1e-4


@dataclass(frozen=True)
class Feasibility:
    """The check's verdict: blocked, and where (the first arc length with no posture)."""

    blocked: bool
    first_blocked_s: float | None
    points: int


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
        self.chain = ChainKinematics(self.plant, self.plant.GetFrameByName(TOOL_FRAME))
        limits = joint_limits(self.plant)
        self.lower, self.upper = limits.position_lower, limits.position_upper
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

    def posture(self, point: np.ndarray, seed: np.ndarray) -> np.ndarray | None:
        """A checked posture with the tip at `point` from `seed`, or None."""
        def tip_error(q):
            return self._at(q)[0].tip - point

        def tip_jacobian(q):
            return self._at(q)[0].J

        def clearance(q):
            return self._at(q)[1].capsule_distance - self.clearance

        def clearance_jacobian(q):
            return self._at(q)[1].JTu

        constraints = [{"type": "eq", "fun": tip_error, "jac": tip_jacobian}]
        if self.table.num_pairs:
            constraints.append({"type": "ineq", "fun": clearance, "jac": clearance_jacobian})
        result = minimize(lambda q: 0.5 * float((q - seed) @ (q - seed)), seed,
                          jac=lambda q: q - seed, bounds=list(zip(self.lower, self.upper)),
                          constraints=constraints, method="SLSQP",
                          options={"maxiter": 200, "ftol": 1e-10})
        q = np.clip(result.x, self.lower, self.upper)
        if np.linalg.norm(tip_error(q)) > TIP_TOLERANCE_M:
            return None
        if self.table.num_pairs and clearance(q).min() < -CLEARANCE_TOLERANCE_M:
            return None
        return q


def path_feasibility(scenario: Scenario, points: int = 25, restarts: int = 10,
                     seed: int = 0) -> Feasibility:
    """The static IK check along the scenario's line (the way out; the way back is the
    same points), from q0."""
    search = PostureSearch(scenario)
    rng = np.random.default_rng(seed)
    q = np.radians(scenario.q0_deg)
    start = search.chain(q, np.zeros(q.size)).tip
    displacement = line_displacement(scenario, start)
    length = float(np.linalg.norm(displacement))
    for s in np.linspace(0.0, length, points):
        point = start + (s / length if length else 0.0) * displacement
        found = search.posture(point, q)
        for _ in range(restarts if found is None else 0):
            found = search.posture(point, rng.uniform(search.lower, search.upper))
            if found is not None:
                break
        if found is None:
            return Feasibility(True, float(s), points)
        q = found
    return Feasibility(False, None, points)
