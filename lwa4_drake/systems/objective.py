"""The null-space objective block: g and ġ from SceneGraph critical points.

Inputs:  chain_kinematics (ArmKinematics at [q; q̇], from ChainKinematicsSystem),
geometry_query (SceneGraph QueryObject).
Outputs: g, g_dot (eq. 17 and its rate), and for logging per pair:
distances (model), capsule_distances (exact), critical_points (nearest link
surface points, 3 per pair), directions (û, 3 per pair).

The same block serves the paper's exponential escape velocity (17)-(18) and
the earlier gradient objectives (16): only the DistanceWeight differs, so a
scenario field swaps them and the ports never change. The gain (v_m or k) is a
numeric parameter of the block's Context.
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
    PairTable,
    compute_critical_points,
)
from lwa4_drake.kinematics import ArmKinematics
from lwa4_drake.objectives import DistanceWeight, objective_vector
from lwa4_drake.robot import NUM_JOINTS
from lwa4_drake.systems.caching import declare_result_cache, declare_vector_outputs


@dataclass(frozen=True)
class ObjectiveResult:
    points: CriticalPoints
    g: np.ndarray
    g_dot: np.ndarray


class NullSpaceObjective(LeafSystem):
    def __init__(
        self,
        table: PairTable,
        weight: DistanceWeight,
        model: DistanceModel,
        gain: float,
    ) -> None:
        super().__init__()
        self.table, self.weight, self.model = table, weight, model
        n, p = NUM_JOINTS, table.num_pairs
        self.kinematics_port = self.DeclareAbstractInputPort(
            "chain_kinematics", AbstractValue.Make(object()))
        self.query_port = self.DeclareAbstractInputPort(
            "geometry_query", AbstractValue.Make(QueryObject())
        )
        self._gain = self.DeclareNumericParameter(BasicVector([gain]))

        def compute(context) -> ObjectiveResult:
            k: ArmKinematics = self.kinematics_port.Eval(context)
            points = compute_critical_points(self.query_port.Eval(context), table, model)
            gain = context.get_numeric_parameter(self._gain).GetAtIndex(0)
            g, g_dot = objective_vector(points, k, weight, gain)
            return ObjectiveResult(points, g, g_dot)

        self._result = declare_result_cache(self, "objective", compute)
        declare_vector_outputs(self, self._result, (
            ("g", n, lambda r: r.g),
            ("g_dot", n, lambda r: r.g_dot),
            ("distances", p, lambda r: r.points.distance),
            ("capsule_distances", p, lambda r: r.points.capsule_distance),
            ("critical_points", 3 * p, lambda r: r.points.surface_point.ravel()),
            ("directions", 3 * p, lambda r: r.points.direction.ravel()),
        ))

    def set_gain(self, context, gain: float) -> None:
        """Set v_m (exponential) or k (gradient objectives) in this block's `context`."""
        context.get_mutable_numeric_parameter(self._gain).SetAtIndex(0, gain)

    def result(self, context) -> ObjectiveResult:
        """The cached computation (critical points, g, ġ) at `context`."""
        return self._result.Eval(context)

