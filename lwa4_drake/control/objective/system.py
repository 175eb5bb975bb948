"""The null-space objective block: g and ġ from SceneGraph critical points (eq. 17).

Inputs:  plant_state [q; q̇], geometry_query (SceneGraph QueryObject), and with
         moving obstacles (a person) obstacle_motion: their segments, velocities and
         accelerations (PersonMotion's body_motion, 18 per part).
Outputs:
  objective  [g (n), ġ (n), d (p), d_capsule (p), surface points (3p), û (3p),
             ḋ (p), û·v_o (p)]: g and ġ feed the controller; the rest (per pair,
             in the scenario's distance model; d_capsule exact; û·v_o the
             obstacle's approach speed) is logged.
  clearance  [d_capsule (p), ḋ (p), J_cᵀn̂ (p·n, row-major), d/dt(J_cᵀn̂)·q̇ − the
             obstacle's û·(a_o + ṫḟ) and u̇·v_o (p), d/dt(J_cᵀn̂)·q̇ alone (p)] on the exact
             capsules, for the safety filter's barrier rows: the last is the rate of the
             robot's own speed along n̂ (its power-and-force-limiting rows), besides
             J_cᵀn̂·q̈ (declared with `with_clearance` only; CLEARANCE_FIELDS + n per pair).

The same block serves the paper's exponential escape velocity (17)-(18) and
the earlier gradient objectives (16): only the DistanceWeight differs, so a
scenario field swaps them and the ports never change. The gain (v_m or k) is
a numeric parameter of the block's Context.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import QueryObject
from pydrake.systems.framework import BasicVector, LeafSystem

from lwa4_drake.common.caching import declare_result_cache
from lwa4_drake.control.objective.kernels import CLEARANCE_FIELDS, objective_tick
from lwa4_drake.control.objective.weights import DistanceWeight
from lwa4_drake.geometry.critical_points import (
    MOTION_SIZE,
    DistanceModel,
    PairQuery,
    PairTable,
)
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.robot.kinematics_kernels import CHAIN_CONSTANTS


class ObjectiveResult(NamedTuple):
    """The "objective" vector, unpacked (pairs in the scenario's distance model)."""

    g: np.ndarray
    g_dot: np.ndarray
    distance: np.ndarray
    capsule_distance: np.ndarray
    surface_point: np.ndarray  # (p, 3)
    direction: np.ndarray  # (p, 3)
    distance_rate: np.ndarray  # (p,) ḋ
    obstacle_rate: np.ndarray  # (p,) û·v_o


@dataclass(frozen=True)
class ObjectiveLayout:
    """Slices of the "objective" output vector for n joints and p pairs."""

    n: int
    p: int

    @property
    def size(self) -> int:
        return 2 * self.n + 10 * self.p

    def unpack(self, values: np.ndarray) -> dict[str, np.ndarray]:
        """Named arrays; works on one vector (size,) or on a log (T, size)."""
        n, p = self.n, self.p
        cut = np.cumsum([n, n, p, p, 3 * p, 3 * p, p])
        g, g_dot, d, d_capsule, surface, direction, d_rate, obstacle_rate = np.split(
            values, cut, axis=-1)
        lead = values.shape[:-1]
        return {"g": g, "g_dot": g_dot, "distances": d, "capsule_distances": d_capsule,
                "critical_points": surface.reshape(lead + (p, 3)),
                "directions": direction.reshape(lead + (p, 3)),
                "distance_rates": d_rate, "obstacle_rates": obstacle_rate}

    def result(self, values: np.ndarray) -> ObjectiveResult:
        """One objective vector, unpacked."""
        u = self.unpack(values)
        return ObjectiveResult(u["g"], u["g_dot"], u["distances"], u["capsule_distances"],
                               u["critical_points"], u["directions"], u["distance_rates"],
                               u["obstacle_rates"])


#: objective_constants's entry from_drake (after the chain's constants and six pair arrays).
FROM_DRAKE = CHAIN_CONSTANTS + 6


def objective_constants(chain: ChainKinematics, table: PairTable, weight: DistanceWeight,
                        model: DistanceModel, look_ahead: float, with_clearance: bool) -> tuple:
    """objective_tick's arguments after q, q̇, the exact distances, the motion rows and the
    gain, read once: the chain's constants, the pairs' geometry and the options
    (control/objective/kernels.py)."""
    geo = table.geometry
    return (*chain.constants, geo["body"], geo["start"], geo["extent"], geo["link_radius"],
            geo["obstacle"], geo["obstacle_radius"], geo["from_drake"],
            model is DistanceModel.LINE, weight.objective.code, weight.decay_length,
            weight.floor, look_ahead, with_clearance)


class NullSpaceObjective(LeafSystem):
    def __init__(
        self,
        chain: ChainKinematics,
        table: PairTable,
        weight: DistanceWeight,
        model: DistanceModel,
        gain: float,
        with_clearance: bool = False,
        look_ahead: float = 0.0,
    ) -> None:
        """`with_clearance`: also compute the "clearance" port (for the safety filter);
        `look_ahead`: τ (s) of a moving obstacle's approach (control/objective/kernels.py)."""
        super().__init__()
        self.table, self.weight, self.model = table, weight, model
        n, p = chain.num_joints, table.num_pairs
        self.layout = ObjectiveLayout(n, p)
        self.state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self.query_port = self.DeclareAbstractInputPort(
            "geometry_query", AbstractValue.Make(QueryObject()))
        self.motion_port = self.DeclareVectorInputPort(
            "obstacle_motion", MOTION_SIZE * table.num_motion_rows) \
            if table.num_motion_rows else None
        self._gain = self.DeclareNumericParameter(BasicVector([gain]))
        query = PairQuery(table)
        no_distances = np.full(p, np.nan)
        static_motion = table.static_motion
        nothing = (np.zeros(self.layout.size), np.zeros(p * (n + CLEARANCE_FIELDS)))
        constants = objective_constants(chain, table, weight, model, look_ahead,
                                        with_clearance)

        def arithmetic(state, distance, gain, motion) -> tuple[np.ndarray, np.ndarray]:
            return objective_tick(state[:n], state[n:], distance, motion, gain, *constants)

        def compute(context) -> tuple[np.ndarray, np.ndarray]:
            if p == 0:
                return nothing
            gain = context.get_numeric_parameter(self._gain).GetAtIndex(0)
            motion = static_motion if self.motion_port is None else table.obstacle_motion(
                self.motion_port.Eval(context))
            distance = query(self.query_port.Eval(context)) if query.needs_query else no_distances
            return arithmetic(self.state_port.Eval(context), distance, gain, motion)

        #: The compiled part of a tick: (state, exact distances, gain, obstacle motion rows)
        #: -> the two vectors.
        self.arithmetic = arithmetic

        if with_clearance:  # two ports from one computation: a cache entry they read
            result = declare_result_cache(self, "objective", compute)
            self._objective_port = self.DeclareVectorOutputPort(
                "objective", self.layout.size,
                lambda context, out: out.SetFromVector(result.Eval(context)[0]))
            self.DeclareVectorOutputPort(
                "clearance", p * (n + CLEARANCE_FIELDS),
                lambda context, out: out.SetFromVector(result.Eval(context)[1]))
        else:  # the port's own cache is enough
            self._objective_port = self.DeclareVectorOutputPort(
                "objective", self.layout.size,
                lambda context, out: out.SetFromVector(compute(context)[0]))

    def set_gain(self, context, gain: float) -> None:
        """Set v_m (exponential) or k (gradient objectives) in this block's `context`."""
        context.get_mutable_numeric_parameter(self._gain).SetAtIndex(0, gain)

    def result(self, context) -> ObjectiveResult:
        """The "objective" vector at `context`, unpacked."""
        return self.layout.result(self._objective_port.Eval(context))
