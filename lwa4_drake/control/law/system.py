"""Feedback-linearizing task-space controller with a null-space sub-task.

    τ = M (J⁺ (ẍ_d + K_v ė + K_p e − J̇q̇) + θ̈_N) + N                      (11)
    ė_N = P (g − q̇),  P = I − J⁺J                                        (12), (35)
    θ̈_N = P ġ + Ṗ g + K_N ė_N,  Ṗ = −(J̇⁺J + J⁺J̇)                        (13), corrected

"paper" is (13) as corrected in SPEC §3; it leaves J θ̈_N = −J̇Pg, so the null
space motion disturbs the main task. "strict" adds J⁺J̇Pg, which makes
J θ̈_N = 0 and, with an exact model, ë + K_v ė + K_p e = 0 (eq. 28).

N is "full" (C(q,q̇)q̇ + gravity) or "gravity" (the paper's Section 6.2 choice).
With K_i > 0, ẍ_d gains K_i ∫e dt (discrete state, clamped): integral action against a
payload or friction the model lacks; ë + K_v ė + K_p e + K_i ∫e = 0. With a
disturbance input τ̂ (control/law/disturbance_observer.py), τ loses τ̂: N becomes N − τ̂; with
a load input m̂, M and N hold a point mass m̂ at the tool (control/law/tool_load.py).
Active joints and task rows select a sub-problem: the paper's Section 6.1 holds
joints 1, 3, 5, 7 and the tip's x–z position. Held joints follow
q̈ = K_p (q_hold − q) − K_v q̇, and the task uses the active joints only.

Inputs: plant_state [q; q̇], desired_motion [x_d, ẋ_d, ẍ_d], objective (g, ġ
first; control/objective/system.py). Outputs: torque (τ of eq. 11), acceleration (the
commanded q̈), controller_log [tip (3), e (3), ė_N (n, zero at held joints),
μ² of the damped pseudo-inverse (1, 0 when undamped), x_d (3), and the
objective vector it used], one log for both blocks.

A periodic check at the control period stops the simulation (ReachedTermination)
when the state or the torque stops being finite or a joint spins faster than
`divergence_speed`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from functools import cached_property
from typing import NamedTuple

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import EventStatus, LeafSystem

from lwa4_drake.common.caching import declare_result_cache
from lwa4_drake.control.law.damping import Damping
from lwa4_drake.control.law.kernels import (
    NOT_FINITE,
    OK,
    controller_tick,
    model_vector,
    saturated_objective,
)
from lwa4_drake.control.law.tool_load import ToolLoad
from lwa4_drake.robot.dynamics import ChainDynamics
from lwa4_drake.robot.dynamics_kernels import chain_dynamics
from lwa4_drake.robot.kinematics import ChainKinematics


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
    divergence_speed: float = 100.0
    #: If set (rad/s, per joint), the null-space velocity target g is saturated there (and
    #: its rate zeroed where it is): the escape velocity (18) may ask for any speed, the
    #: drives cannot give it.
    null_space_speed_limits: tuple[float, ...] | None = None
    #: Integral action on the task error (1/s³; 0: none) and the clamp (m/s²) of its share.
    ki: float = 0.0
    integral_limit: float = 10.0
    #: An input `disturbance` τ̂ (control/law/disturbance_observer.py) the torque cancels.
    disturbance_input: bool = False

    @cached_property
    def speed_limits(self) -> np.ndarray:
        """The null-space target's bound |g| (rad/s) per joint, or empty: none."""
        limits = self.null_space_speed_limits
        return np.zeros(0) if limits is None else np.asarray(limits, dtype=float)

    @cached_property
    def selection(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(active, held, rows) index arrays."""
        active = np.array(sorted(self.active_joints), dtype=np.int64)
        held = np.setdiff1d(np.arange(self.num_joints), active).astype(np.int64)
        return active, held, np.array(sorted(self.task_rows), dtype=np.int64)


def law_constants(chain: ChainKinematics, q_hold: np.ndarray, settings: ControllerSettings
                  ) -> tuple:
    """controller_tick's arguments after q, q̇, M, N, the desired motion and the objective,
    read once: q_hold, the chain's constants, the gains, the law, the damping, the joint and
    row selection and the divergence speed (control/law/kernels.py)."""
    return (np.asarray(q_hold, dtype=float), *chain.constants,
            np.array([settings.kp, settings.kv, settings.kn]),
            settings.null_space is NullSpaceLaw.STRICT,
            np.array([settings.damping.threshold, settings.damping.max_damping]),
            *settings.selection, settings.divergence_speed)


class ControllerTick(NamedTuple):
    torque: np.ndarray
    qddot: np.ndarray
    log: np.ndarray  # controller_log
    model: np.ndarray | None  # the "model" port's vector, when declared
    status: int  # control.law.kernels's OK, NOT_FINITE or TOO_FAST


#: controller_log holds tip (3), e (3), μ² (1), x_d (3) beside ė_N (n), then the objective.
LOG_SIZE_EXTRA = 10


class TaskSpaceController(LeafSystem):
    """Eq. (11) as a Drake block; the tip is the chain's tool point."""

    def __init__(
        self,
        plant: MultibodyPlant,
        chain: ChainKinematics,
        q_hold: np.ndarray,
        settings: ControllerSettings,
        period: float,
        objective_size: int,
        with_model: bool = False,
        load: ToolLoad | None = None,
    ) -> None:
        """`with_model`: also output "model" = [M (n²), C(q, q̇)q̇ (n), J (3n)] (for the
        safety filter). `load`: an input load_mass m̂ (kg) that the model holds at the tool
        (control/law/tool_load.py)."""
        super().__init__()
        self.settings, self.load = settings, load
        n = chain.num_joints
        self.state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self.motion_port = self.DeclareVectorInputPort("desired_motion", 9)
        self.objective_port = self.DeclareVectorInputPort("objective", objective_size)
        self.disturbance_port = self.DeclareVectorInputPort("disturbance", n) \
            if settings.disturbance_input else None
        self.load_port = self.DeclareVectorInputPort("load_mass", 1) \
            if load is not None else None
        dynamics_constants = model_constants(plant, chain, load)
        full = settings.nonlinear_terms is NonlinearTerms.FULL
        constants = law_constants(chain, q_hold, settings)
        limits = settings.speed_limits

        def arithmetic(state, M, N, motion, objective) -> tuple:
            if limits.size:
                objective = saturated_objective(objective, limits)
            return controller_tick(state[:n], state[n:], M, N, motion, objective, *constants)

        with_integral = declare_integral(self, settings, period,
                                         lambda c: self._tick.Eval(c).log[3:6])

        def compute(context) -> ControllerTick:
            state = self.state_port.Eval(context)
            load_mass = None if load is None else float(self.load_port.Eval(context)[0])
            M, N, bias = self.model_terms(state, load_mass)
            if self.disturbance_port is not None:  # τ = (11) − τ̂: N as the plant has it
                N = N - self.disturbance_port.Eval(context)
            motion = with_integral(context, self.motion_port.Eval(context))
            torque, qddot, log, J, status = arithmetic(
                state, M, N, motion, self.objective_port.Eval(context))
            model = model_vector(M, bias, J) if with_model else None
            return ControllerTick(torque, qddot, log, model, status)

        def model_terms(state: np.ndarray, load_mass: float | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            M, bias, gravity = chain_dynamics(state[:n], state[n:],
                                              *dynamics_constants(load_mass))
            return M, (bias - gravity if full else -gravity), bias

        #: The model's part of a tick: the state (and the load m̂ held) -> (M, N, C(q, q̇)q̇),
        #: by the compiled CRBA and RNEA from the plant's parameters (robot/dynamics.py).
        self.model_terms = model_terms
        #: The compiled part of a tick: (state, M, N, [x_d, ẋ_d, ẍ_d], objective) -> the tick.
        self.arithmetic = arithmetic

        self._tick = declare_result_cache(self, "controller_tick", compute)
        self.DeclareVectorOutputPort(
            "torque", n, lambda c, out: out.SetFromVector(self._tick.Eval(c).torque))
        self.DeclareVectorOutputPort(
            "acceleration", n, lambda c, out: out.SetFromVector(self._tick.Eval(c).qddot))
        self.DeclareVectorOutputPort(
            "controller_log", n + LOG_SIZE_EXTRA + objective_size,
            lambda c, out: out.SetFromVector(self._tick.Eval(c).log))
        if with_model:
            self.DeclareVectorOutputPort(
                "model", n * n + 4 * n,
                lambda c, out: out.SetFromVector(self._tick.Eval(c).model))
        self.DeclarePeriodicPublishEvent(period, 0.0, self._check_divergence)

    def _check_divergence(self, context) -> EventStatus:
        return divergence_event(self, self._tick.Eval(context).status, context.get_time(),
                                self.settings.divergence_speed)

    def tick(self, context) -> ControllerTick:
        """The cached tick at `context`: τ, the commanded q̈, the log vector."""
        return self._tick.Eval(context)

    def log(self, context) -> dict[str, np.ndarray]:
        """The controller_log vector at `context`, unpacked."""
        return unpack_log(self._tick.Eval(context).log, self.settings.num_joints)


def model_constants(plant: MultibodyPlant, chain: ChainKinematics, load: ToolLoad | None
                    ) -> Callable[[float | None], tuple]:
    """chain_dynamics's constants after q and q̇ for a load m̂ (kg) held at the tool (None:
    the model without a load, read once; robot/dynamics.py)."""
    dynamics = ChainDynamics(plant, chain)
    unloaded = dynamics.constants
    if load is None:
        return lambda mass=None: unloaded
    point = load.body.body_frame().CalcPose(  # the load's point in the chain's last body
        plant.CreateDefaultContext(), chain.bodies[-1].body_frame()) @ load.point
    return lambda mass=None: unloaded if mass is None else dynamics.holding(mass, point)


def declare_integral(system: LeafSystem, settings: ControllerSettings, period: float,
                     error: Callable) -> Callable:
    """With K_i > 0, z = ∫e dt as a discrete state of `system`, `error(context)` the task
    error e of the tick, clamped (anti-windup); returns `feed(context, motion)`: the desired
    motion [x_d, ẋ_d, ẍ_d] with ẍ_d + K_i z (the motion itself without integral action)."""
    if not settings.ki > 0.0:
        return lambda context, motion: motion
    bound = settings.integral_limit / settings.ki
    index = system.DeclareDiscreteState(3)

    def integrate(context, discrete_state) -> None:
        z = context.get_discrete_state(index).value()
        discrete_state.get_mutable_vector(index).set_value(
            np.clip(z + error(context) * period, -bound, bound))

    def feed(context, motion: np.ndarray) -> np.ndarray:
        motion = motion.copy()
        motion[6:9] += settings.ki * context.get_discrete_state(index).value()
        return motion

    system.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, integrate)
    return feed


def divergence_event(system: LeafSystem, status: int, t: float, divergence_speed: float
                     ) -> EventStatus:
    """The periodic check's verdict on a tick's status (control/law/kernels.py)."""
    if status == OK:
        return EventStatus.DidNothing()
    if status == NOT_FINITE:
        return EventStatus.ReachedTermination(system, f"non-finite state or torque at "
                                                      f"t = {t:.4f} s")
    return EventStatus.ReachedTermination(
        system, f"joint speed above {divergence_speed} rad/s at t = {t:.4f} s")


def unpack_log(values: np.ndarray, n: int) -> dict[str, np.ndarray]:
    """Named arrays of a controller_log vector or log (T, size); "objective" is the
    objective vector it carries (control/objective/system.py ObjectiveLayout)."""
    tip, e, e_null, damping, x_d, objective = np.split(
        values, np.cumsum([3, 3, n, 1, 3]), axis=-1)
    return {"tip_position": tip, "task_error": e, "null_space_error": e_null,
            "damping": damping[..., 0], "x_desired": x_d, "objective": objective}
