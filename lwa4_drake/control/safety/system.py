"""The safety filter block: a torque-level, task-consistent control-barrier-function QP.

Between the controller and the zero-order hold: it takes the torque and the
acceleration that eq. (11) commands and returns the torque of the nearest
acceleration (in the metric of M) that keeps every link outside the clearance
d_s, changing the null-space motion first and the task only when it must
(control/safety/kernels.py states the rows, the stages and the guarantees).

Inputs: plant_state [q; q̇], nominal_torque, nominal_acceleration and model
[M, C(q, q̇)q̇, J] (from the controller), clearance (from the objective block:
exact capsule distances, ḋ, J_cᵀn̂ and d/dt(J_cᵀn̂)·q̇ per pair). Outputs:
torque, safety_log [stage (0 inactive, 1 null space, 2 task yields, 3 without
the speed rows, 4 least violation: no stage holds every row, 5 passed on: not even
that solved),
clearance rows, |J Δq̈| (m/s²), the least h = d − d_s over all pairs (m; the
activation distance − d_s without obstacles), unreachable rows (violated
clearance rows no joint can change)].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import LeafSystem

from lwa4_drake.common.caching import declare_result_cache
from lwa4_drake.control.law.system import ControllerSettings, NonlinearTerms
from lwa4_drake.control.safety.kernels import safety_filter

LOG_SIZE = 5


@dataclass(frozen=True)
class SafetySettings:
    """d_s (m) of each pair, activation distance (m), CBF gains k₀ (1/s²) and k₁ (1/s), the
    yield weight, the joint-speed barrier (gain k_v, 1/s) with its limits (rad/s), and the
    metric's inertia floor ρ (kg·m²)."""

    clearances: np.ndarray
    activation_distance: float
    k0: float
    k1: float
    task_may_yield: bool
    yield_weight: float
    effort: np.ndarray
    speed_limits: np.ndarray
    speed_gain: float
    joint_speed_limits: bool
    inertia_floor: float


class SafetyFilter(LeafSystem):
    def __init__(self, num_joints: int, num_pairs: int, control: ControllerSettings,
                 safety: SafetySettings) -> None:
        super().__init__()
        n, p, s = num_joints, num_pairs, safety
        self.state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self.torque_port = self.DeclareVectorInputPort("nominal_torque", n)
        self.acceleration_port = self.DeclareVectorInputPort("nominal_acceleration", n)
        self.model_port = self.DeclareVectorInputPort("model", n * n + 4 * n)
        self.clearance_port = self.DeclareVectorInputPort("clearance", p * (n + 3))
        active, _, rows = control.selection
        gravity_only = control.nonlinear_terms is NonlinearTerms.GRAVITY
        gains = np.array([s.activation_distance, s.k0, s.k1, s.yield_weight, s.speed_gain,
                          s.inertia_floor])
        clearances = np.broadcast_to(np.asarray(s.clearances, dtype=float), (p,)).copy()

        def compute(context):
            tau, _, stage, count, task_change, min_h, unreachable = safety_filter(
                self.state_port.Eval(context), self.model_port.Eval(context),
                self.acceleration_port.Eval(context), self.torque_port.Eval(context),
                self.clearance_port.Eval(context), clearances, gravity_only, active, rows, gains,
                s.task_may_yield, s.effort, s.speed_limits, s.joint_speed_limits)
            return tau, np.array([stage, count, task_change, min_h, unreachable])

        self._result = declare_result_cache(self, "filtered", compute)
        self.DeclareVectorOutputPort(
            "torque", n, lambda c, out: out.SetFromVector(self._result.Eval(c)[0]))
        self.DeclareVectorOutputPort(
            "safety_log", LOG_SIZE, lambda c, out: out.SetFromVector(self._result.Eval(c)[1]))
