"""Feedback-linearizing task-space controller with a null-space sub-task.

    τ = M (J⁺ (ẍ_d + K_v ė + K_p e − J̇q̇) + θ̈_N) + N                      (11)
    ė_N = P (g − q̇),  P = I − J⁺J                                        (12), (35)
    θ̈_N = P ġ + Ṗ g + K_N ė_N,  Ṗ = −(J̇⁺J + J⁺J̇)                        (13), corrected

"paper" is (13) as corrected in SPEC §3; it leaves J θ̈_N = −J̇Pg, so the null
space motion disturbs the main task. "strict" adds J⁺J̇Pg, which makes
J θ̈_N = 0 and, with an exact model, ë + K_v ė + K_p e = 0 (eq. 28).

N is "full" (C(q,q̇)q̇ + gravity) or "gravity" (the paper's Section 6.2 choice).
Active joints and task rows select a sub-problem: the paper's Section 6.1 holds
joints 1, 3, 5, 7 and the tip's x–z position. Held joints follow
q̈ = K_p (q_hold − q) − K_v q̇, and the task uses the active joints only.

Inputs: plant_state (for M and N), chain_kinematics (J, J̇ of the tip, from
ChainKinematicsSystem), x_desired, xdot_desired, xddot_desired, g, g_dot.
Outputs: torque, and for logging tip_position, task_error, null_space_error
(zero at held joints), pseudo_inverse_damping (μ², 0 when undamped).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from functools import cached_property

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import LeafSystem

from lwa4_drake.kinematics import ArmKinematics
from lwa4_drake.pseudo_inverse import (
    Damping,
    null_space_projector,
    pseudo_inverse,
    pseudo_inverse_rate,
)
from lwa4_drake.systems.caching import (
    declare_plant_context_cache,
    declare_result_cache,
    declare_vector_outputs,
)


class NonlinearTerms(str, Enum):
    FULL = "full"
    GRAVITY = "gravity"


class NullSpaceLaw(str, Enum):
    PAPER = "paper"
    STRICT = "strict"


@dataclass(frozen=True)
class ControllerSettings:
    kp: float = 200.0
    kv: float = 200.0
    kn: float = 170.0
    nonlinear_terms: NonlinearTerms = NonlinearTerms.GRAVITY
    null_space: NullSpaceLaw = NullSpaceLaw.PAPER
    damping: Damping = Damping()
    active_joints: tuple[int, ...] = (0, 1, 2, 3, 4, 5, 6)  # 0-based
    task_rows: tuple[int, ...] = (0, 1, 2)
    num_joints: int = 7

    @cached_property
    def selection(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(active, held, rows) index arrays, or None when all joints and rows take part."""
        act = np.array(sorted(self.active_joints))
        held = np.setdiff1d(np.arange(self.num_joints), act)
        rows = np.array(sorted(self.task_rows))
        if held.size == 0 and rows.size == 3:
            return None
        return act, held, rows


@dataclass(frozen=True)
class ControlTerms:
    """Everything one evaluation of (11)-(13) computes, for outputs and tests."""

    torque: np.ndarray
    tip: np.ndarray
    task_error: np.ndarray
    null_space_error: np.ndarray
    qddot: np.ndarray
    damping: float


def task_space_law(
    q: np.ndarray,
    qdot: np.ndarray,
    M: np.ndarray,
    N: np.ndarray,
    tip: np.ndarray,
    J_full: np.ndarray,
    J_dot_full: np.ndarray,
    x_d: np.ndarray,
    xdot_d: np.ndarray,
    xddot_d: np.ndarray,
    g: np.ndarray,
    g_dot: np.ndarray,
    q_hold: np.ndarray,
    settings: ControllerSettings,
) -> ControlTerms:
    """Eqs. (11)-(13) on plain arrays (J, J̇ of the tip over all joints)."""
    kp, kv, kn = settings.kp, settings.kv, settings.kn
    e = x_d - tip
    e_rate = xdot_d - J_full @ qdot
    task_acc = xddot_d + kv * e_rate + kp * e - J_dot_full @ qdot
    selection = settings.selection
    if selection is None:  # every joint and every task axis: no sub-problem
        J, J_dot, g_a, g_dot_a, qdot_a = J_full, J_dot_full, g, g_dot, qdot
    else:
        act, held, rows = selection
        qddot_held = kp * (q_hold[held] - q[held]) - kv * qdot[held]
        task_acc = task_acc[rows] - J_full[np.ix_(rows, held)] @ qddot_held
        J, J_dot = J_full[np.ix_(rows, act)], J_dot_full[np.ix_(rows, act)]
        g_a, g_dot_a, qdot_a = g[act], g_dot[act], qdot[act]
    pinv = pseudo_inverse(J, settings.damping)
    P = null_space_projector(J, pinv.J_pinv)
    P_dot = -(pseudo_inverse_rate(J, J_dot, pinv) @ J + pinv.J_pinv @ J_dot)
    e_null = P @ (g_a - qdot_a)
    theta_ddot = P @ g_dot_a + P_dot @ g_a + kn * e_null
    if settings.null_space is NullSpaceLaw.STRICT:
        theta_ddot = theta_ddot + pinv.J_pinv @ (J_dot @ (P @ g_a))
    qddot_a = pinv.J_pinv @ task_acc + theta_ddot
    if selection is None:
        qddot, null_space_error = qddot_a, e_null
    else:
        qddot, null_space_error = np.zeros(q.size), np.zeros(q.size)
        qddot[held], qddot[act], null_space_error[act] = qddot_held, qddot_a, e_null
    return ControlTerms(
        torque=M @ qddot + N,
        tip=tip,
        task_error=e,
        null_space_error=null_space_error,
        qddot=qddot,
        damping=pinv.damping,
    )


class TaskSpaceController(LeafSystem):
    """Eq. (11) as a Drake block; the tip is the chain's tool point."""

    def __init__(
        self,
        plant: MultibodyPlant,
        q_hold: np.ndarray,
        settings: ControllerSettings,
    ) -> None:
        super().__init__()
        self.settings = settings
        nq, n = plant.num_positions(), plant.num_velocities()
        self.state_port = self.DeclareVectorInputPort("plant_state", nq + n)
        self.kinematics_port = self.DeclareAbstractInputPort(
            "chain_kinematics", AbstractValue.Make(object()))
        self.x_port = self.DeclareVectorInputPort("x_desired", 3)
        self.xdot_port = self.DeclareVectorInputPort("xdot_desired", 3)
        self.xddot_port = self.DeclareVectorInputPort("xddot_desired", 3)
        self.g_port = self.DeclareVectorInputPort("g", n)
        self.g_dot_port = self.DeclareVectorInputPort("g_dot", n)
        plant_context = declare_plant_context_cache(self, plant, self.state_port)
        q_hold = np.asarray(q_hold, dtype=float)

        def compute(context) -> ControlTerms:
            pc = plant_context.Eval(context)
            k: ArmKinematics = self.kinematics_port.Eval(context)
            N = -plant.CalcGravityGeneralizedForces(pc)
            if settings.nonlinear_terms is NonlinearTerms.FULL:
                N = N + plant.CalcBiasTerm(pc)
            return task_space_law(
                k.q, k.qdot, plant.CalcMassMatrix(pc), N, k.tip, k.J, k.J_dot,
                self.x_port.Eval(context), self.xdot_port.Eval(context),
                self.xddot_port.Eval(context), self.g_port.Eval(context),
                self.g_dot_port.Eval(context), q_hold, settings,
            )

        self._terms = declare_result_cache(self, "control_terms", compute)
        declare_vector_outputs(self, self._terms, (
            ("torque", n, lambda t: t.torque),
            ("tip_position", 3, lambda t: t.tip),
            ("task_error", 3, lambda t: t.task_error),
            ("null_space_error", n, lambda t: t.null_space_error),
            ("pseudo_inverse_damping", 1, lambda t: [t.damping]),
        ))

    def terms(self, context) -> ControlTerms:
        return self._terms.Eval(context)
