"""The null-space objective block: g and ġ from SceneGraph critical points (eq. 17).

Inputs:  plant_state [q; q̇], geometry_query (SceneGraph QueryObject).
Outputs:
  objective  [g (n), ġ (n), d (p), d_capsule (p), surface points (3p), û (3p)]:
             g and ġ feed the controller; the rest (per pair, in the scenario's
             distance model; d_capsule exact) is logged.
  clearance  [d_capsule (p), ḋ (p), J_cᵀn̂ (p·n, row-major), d/dt(J_cᵀn̂)·q̇ (p)]
             on the exact capsules, for the safety filter's barrier rows.

The same block serves the paper's exponential escape velocity (17)-(18) and
the earlier gradient objectives (16): only the DistanceWeight differs, so a
scenario field swaps them and the ports never change. The gain (v_m or k) is
a numeric parameter of the block's Context.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import QueryObject
from pydrake.systems.framework import BasicVector, LeafSystem

from lwa4_drake.critical_points import (
    CriticalPoints,
    DistanceModel,
    PairQuery,
    PairTable,
    compute_critical_points,
)
from lwa4_drake.kinematics import ChainKinematics
from lwa4_drake.objectives import DistanceWeight
from lwa4_drake.systems.caching import declare_result_cache


@dataclass(frozen=True)
class ObjectiveResult:
    points: CriticalPoints  # in the scenario's distance model
    clearance: np.ndarray  # the "clearance" port's vector (module docstring)
    g: np.ndarray
    g_dot: np.ndarray


@dataclass(frozen=True)
class ObjectiveLayout:
    """Slices of the "objective" output vector for n joints and p pairs."""

    n: int
    p: int

    @property
    def size(self) -> int:
        return 2 * self.n + 8 * self.p

    def pack(self, r: ObjectiveResult) -> np.ndarray:
        pts = r.points
        return np.concatenate((r.g, r.g_dot, pts.distance, pts.capsule_distance,
                               pts.surface_point.ravel(), pts.direction.ravel()))

    def unpack(self, values: np.ndarray) -> dict[str, np.ndarray]:
        """Named arrays; works on one vector (size,) or on a log (T, size)."""
        n, p = self.n, self.p
        cut = np.cumsum([n, n, p, p, 3 * p])
        g, g_dot, d, d_capsule, surface, direction = np.split(values, cut, axis=-1)
        lead = values.shape[:-1]
        return {"g": g, "g_dot": g_dot, "distances": d, "capsule_distances": d_capsule,
                "critical_points": surface.reshape(lead + (p, 3)),
                "directions": direction.reshape(lead + (p, 3))}


class NullSpaceObjective(LeafSystem):
    def __init__(
        self,
        chain: ChainKinematics,
        table: PairTable,
        weight: DistanceWeight,
        model: DistanceModel,
        gain: float,
    ) -> None:
        super().__init__()
        self.table, self.weight, self.model = table, weight, model
        n, p = chain.num_joints, table.num_pairs
        self.layout = ObjectiveLayout(n, p)
        self.state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self.query_port = self.DeclareAbstractInputPort(
            "geometry_query", AbstractValue.Make(QueryObject()))
        self._gain = self.DeclareNumericParameter(BasicVector([gain]))
        query = PairQuery(table)
        none = CriticalPoints(*(np.zeros(s) for s in ((0,), (0,), (0, 3), (0, 3), (0, n),
                                                       (0, n), (0,))))

        def compute(context) -> ObjectiveResult:
            state = self.state_port.Eval(context)
            if p == 0:
                return ObjectiveResult(none, np.zeros(0), np.zeros(n), np.zeros(n))
            kinematics = chain(state[:n], state[n:])
            measured = query(self.query_port.Eval(context))
            points = compute_critical_points(table, measured, kinematics, model)
            exact = points if model is DistanceModel.CAPSULE else compute_critical_points(
                table, measured, kinematics, DistanceModel.CAPSULE)
            clearance = np.concatenate((exact.capsule_distance, exact.distance_rate,
                                        exact.JTu.ravel(), exact.JTu_rate @ state[n:]))
            gain = context.get_numeric_parameter(self._gain).GetAtIndex(0)
            g, g_dot = weight.objective_vector(points, gain)
            return ObjectiveResult(points, clearance, g, g_dot)

        self._result = declare_result_cache(self, "objective", compute)
        self.DeclareVectorOutputPort(
            "objective", self.layout.size,
            lambda context, out: out.SetFromVector(self.layout.pack(self._result.Eval(context))))
        self.DeclareVectorOutputPort(
            "clearance", p * (n + 3),
            lambda context, out: out.SetFromVector(self._result.Eval(context).clearance))

    def set_gain(self, context, gain: float) -> None:
        """Set v_m (exponential) or k (gradient objectives) in this block's `context`."""
        context.get_mutable_numeric_parameter(self._gain).SetAtIndex(0, gain)

    def result(self, context) -> ObjectiveResult:
        """The cached computation (critical points, g, ġ) at `context`."""
        return self._result.Eval(context)

