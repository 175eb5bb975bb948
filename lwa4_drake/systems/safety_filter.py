"""The safety filter block: a torque-level, task-consistent control-barrier-function QP.

Between the controller and the zero-order hold: it takes the torque and the
acceleration that eq. (11) commands and returns the torque of the nearest
acceleration (in the metric of M) that keeps every link outside the clearance
d_s, changing the null-space motion first and the task only when it must
(compiled/safety.py states the rows, the stages and the guarantees).

Inputs: plant_state [q; q̇], nominal_torque, nominal_acceleration (from the
controller), clearance (from the objective block: exact capsule distances, ḋ,
J_cᵀn̂ and d/dt(J_cᵀn̂)·q̇ per pair). Outputs: torque, safety_log [stage (0
inactive, 1 null space, 2 task yields, 3 clearance rows only, 4 infeasible),
clearance rows, |J Δq̈| (m/s²), min h over the rows (m)].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import LeafSystem

from lwa4_drake.compiled.safety import safety_filter
from lwa4_drake.kinematics import ChainKinematics
from lwa4_drake.systems.caching import declare_plant_context_cache, declare_result_cache
from lwa4_drake.systems.controller import ControllerSettings, NonlinearTerms

LOG_SIZE = 4


@dataclass(frozen=True)
class SafetySettings:
    """d_s (m), activation distance (m), CBF gains k₀ (1/s²) and k₁ (1/s), the yield weight,
    and the joint-speed barrier (gain k_v, 1/s) with its limits (rad/s)."""

    clearance: float
    activation_distance: float
    k0: float
    k1: float
    task_may_yield: bool
    yield_weight: float
    effort: np.ndarray
    speed_limits: np.ndarray
    speed_gain: float
    joint_speed_limits: bool


class SafetyFilter(LeafSystem):
    def __init__(self, plant: MultibodyPlant, chain: ChainKinematics, num_pairs: int,
                 control: ControllerSettings, safety: SafetySettings) -> None:
        super().__init__()
        n = chain.num_joints
        self.state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self.torque_port = self.DeclareVectorInputPort("nominal_torque", n)
        self.acceleration_port = self.DeclareVectorInputPort("nominal_acceleration", n)
        self.clearance_port = self.DeclareVectorInputPort("clearance", num_pairs * (n + 3))
        plant_context = declare_plant_context_cache(self, plant, self.state_port)
        active, _, rows = control.selection
        gravity_only = control.nonlinear_terms is NonlinearTerms.GRAVITY
        p, s = num_pairs, safety

        def compute(context):
            state = self.state_port.Eval(context)
            q, qdot = state[:n], state[n:]
            pc = plant_context.Eval(context)
            M = plant.CalcMassMatrix(pc)
            # The law compensates gravity only: the plant adds −M⁻¹Cq̇ to the commanded q̈.
            delta = -np.linalg.solve(M, plant.CalcBiasTerm(pc)) if gravity_only else np.zeros(n)
            J = chain(q, qdot).J[np.ix_(rows, active)]
            c = self.clearance_port.Eval(context)
            tau, _, stage, count, task_change, min_h = safety_filter(
                qdot, M, self.acceleration_port.Eval(context), self.torque_port.Eval(context),
                delta, c[:p], c[p:2 * p], c[2 * p:2 * p + p * n].reshape(p, n), c[-p:] if p else
                c[:0], J, active, s.clearance, s.activation_distance, s.k0, s.k1,
                s.task_may_yield, s.yield_weight, s.effort, s.speed_limits, s.speed_gain,
                s.joint_speed_limits)
            return tau, np.array([stage, count, task_change, min_h])

        self._result = declare_result_cache(self, "filtered", compute)
        self.DeclareVectorOutputPort(
            "torque", n, lambda c, out: out.SetFromVector(self._result.Eval(c)[0]))
        self.DeclareVectorOutputPort(
            "safety_log", LOG_SIZE, lambda c, out: out.SetFromVector(self._result.Eval(c)[1]))
