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
clearance rows no joint can change)]; stage 6 is "limits softened": with hard limits,
not even the least clearance violation kept the joint limits within the efforts.

With hard joint limits, a scaled path or power and force limiting the log has three more
entries: the limit rows that made the filter act, δs (m/s²), the change of the path
acceleration, and the contact speed rows that made the filter act. A scaled
path adds the input path_state (control/path_scaling.py) and the output
path_acceleration, s̈ = s̈_nom + δs, which the path block integrates. A perceived scene adds
the input clearance_margin: each pair's d_s grows by it (perception/tracker.py). With an
acceleration error time constant, the block measures each period how far the arm's
acceleration fell from the one it commanded, and its joint limit rows hold against that
(discrete state; acceleration_error.py).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from pydrake.systems.framework import LeafSystem

from lwa4_drake.common.caching import declare_result_cache
from lwa4_drake.control.law.system import ControllerSettings, NonlinearTerms
from lwa4_drake.control.objective.kernels import CLEARANCE_FIELDS
from lwa4_drake.control.path_scaling import PATH_STATE_SIZE
from lwa4_drake.control.safety.acceleration_error import measured_error
from lwa4_drake.control.safety.contact_speed import CONTACT_SPEED_TARGET, REGION_FIELDS
from lwa4_drake.control.safety.kernels import SPEED_TARGET, safety_filter

LOG_SIZE = 5
#: With hard limits, a scaled path or contact speed rows: + [limit rows that triggered, δs,
#: contact speed rows that triggered].
LIMITS_LOG_SIZE = LOG_SIZE + 3
DELTA_S_COLUMN = LOG_SIZE + 1


@dataclass(frozen=True)
class SafetySettings:
    """d_s (m) of each pair, activation distance (m), CBF gains k₀ (1/s²) and k₁ (1/s), the
    yield weight, the joint-speed barrier (gain k_v, 1/s) with its limits (rad/s), the
    metric's inertia floor ρ (kg·m²), the control period (s); with `hard_limits`, the joint
    position range (rad), its barrier's gains and the speed target; with `scaled_path`, δs's weight
    (control/safety/limits.py); with `contact_regions`, power and force limiting."""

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
    control_period: float  # s: a scaled path integrates s̈ over it
    hard_limits: bool = False
    position_lower: np.ndarray = field(default_factory=lambda: np.zeros(0))
    position_upper: np.ndarray = field(default_factory=lambda: np.zeros(0))
    position_k0: float = 16.0
    position_k1: float = 8.0
    #: The fraction of the URDF's speeds the hard speed rows aim at.
    speed_target: float = SPEED_TARGET
    scaled_path: bool = False
    path_weight: float = 1e3
    #: (p, REGION_FIELDS) each pair's body region [F, k, m_H, cap] for the contact speed
    #: rows (control/safety/contact_speed.py; F = inf: none for that pair), or (0, 4): off.
    contact_regions: np.ndarray = field(default_factory=lambda: np.zeros((0, REGION_FIELDS)))
    #: The fraction of each region's permissible speed the contact speed rows aim at.
    pfl_speed_target: float = CONTACT_SPEED_TARGET
    #: Each pair's d_s grows by the input `clearance_margin` (m) each tick: the tracker's
    #: error bound when the scene is perceived (perception/observer.py).
    margin_input: bool = False
    #: Each pair's r_link + r_obstacle (m): with a margin, the contact speed rows bound the
    #: robot's speed towards the part over every direction the true geometry may have.
    pair_radii: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: T (s) of the measured acceleration error that the joint limit rows hold against
    #: (acceleration_error.py; 0: none, the model trusted).
    limit_error_time_constant: float = 0.0


class FilterConstants(NamedTuple):
    """The filter's settings as safety_filter takes them, read once (control/safety/kernels.py)."""

    clearances: np.ndarray  # (p,) d_s of each pair, before the tracker's margin
    arguments: tuple  # safety_filter's arguments after acceleration_error
    extended: bool  # the log has the limits' three entries (LIMITS_LOG_SIZE)
    error_gain: float  # h/T of the measured acceleration error (0: none measured)


def filter_constants(num_joints: int, num_pairs: int, control: ControllerSettings,
                     safety: SafetySettings) -> FilterConstants:
    """The filter's constants from its settings, for n joints and p pairs (a joint range or a
    region table of the wrong size is refused)."""
    n, p, s = num_joints, num_pairs, safety
    active, _, rows = control.selection
    gravity_only = control.nonlinear_terms is NonlinearTerms.GRAVITY
    gains = np.array([s.activation_distance, s.k0, s.k1, s.yield_weight, s.speed_gain,
                      s.inertia_floor, s.position_k0, s.position_k1, s.path_weight,
                      s.control_period, s.speed_target, s.pfl_speed_target])
    clearances = np.broadcast_to(np.asarray(s.clearances, dtype=float), (p,)).copy()
    lower, upper = (np.asarray(s.position_lower, dtype=float),
                    np.asarray(s.position_upper, dtype=float))
    if s.hard_limits and not (lower.shape == upper.shape == (n,)):
        raise ValueError(f"hard joint limits need the {n} joints' position range, got "
                         f"{lower.shape} and {upper.shape}")
    regions = np.asarray(s.contact_regions, dtype=float).reshape(-1, REGION_FIELDS)
    if regions.shape[0] not in (0, p):
        raise ValueError(f"contact_regions needs a row for each of the {p} pairs, got "
                         f"{regions.shape[0]}")
    radii = np.asarray(s.pair_radii, dtype=float)
    radii = np.zeros(p) if radii.size == 0 else np.broadcast_to(radii, (p,)).copy()
    T = s.limit_error_time_constant
    return FilterConstants(
        clearances, (gravity_only, active, rows, gains, s.task_may_yield, s.effort,
                     s.speed_limits, s.joint_speed_limits, s.hard_limits, lower, upper,
                     regions, radii),
        s.hard_limits or s.scaled_path or regions.shape[0] > 0,
        min(s.control_period / T, 1.0) if T > 0 else 0.0)


def filter_outputs(result: tuple, path: np.ndarray, extended: bool
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(τ, safety_log, [s̈ = s̈_nom + δs], the q̈ at τ) of safety_filter's `result`."""
    tau, qddot, stage, count, task_change, min_h, unreachable, limit_rows, delta_s, \
        contact_rows = result
    log = [stage, count, task_change, min_h, unreachable]
    if extended:
        log += [limit_rows, delta_s, contact_rows]
    s_ddot = path[2] + delta_s if path.size else 0.0
    return tau, np.array(log), np.array([s_ddot]), qddot


def declare_error_memory(system: LeafSystem, num_joints: int, period: float, gain: float,
                         qdot: Callable, qddot: Callable) -> Callable:
    """With a gain h/T > 0, the measured acceleration error as a discrete state of `system`:
    [q̇ and the q̈ commanded at the last update, ε̂, whether there was one, its time], updated
    every `period` from `qdot(context)` and the tick's commanded `qddot(context)`
    (acceleration_error.py). Returns `estimate(context)`: ε̂, a writable copy (the kernel's one
    signature), zeros without one."""
    n = num_joints
    if not gain > 0.0:
        nothing = np.zeros(n)
        return lambda context: nothing
    memory = system.DeclareDiscreteState(3 * n + 2)

    def measure(context, discrete_state) -> None:
        x, t, v = context.get_discrete_state(memory).value(), context.get_time(), qdot(context)
        error = x[2 * n:3 * n]
        if x[3 * n] > 0.0 and t > x[3 * n + 1]:  # (the hardware path skips late ticks)
            error = measured_error(error, v, x[:n], x[n:2 * n], t - x[3 * n + 1], gain)
        discrete_state.get_mutable_vector(memory).set_value(
            np.concatenate([v, qddot(context), error, [1.0, t]]))

    system.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, measure)
    return lambda context: context.get_discrete_state(memory).value()[2 * n:3 * n].copy()


class SafetyFilter(LeafSystem):
    def __init__(self, num_joints: int, num_pairs: int, control: ControllerSettings,
                 safety: SafetySettings) -> None:
        super().__init__()
        n, p, s = num_joints, num_pairs, safety
        self.state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self.torque_port = self.DeclareVectorInputPort("nominal_torque", n)
        self.acceleration_port = self.DeclareVectorInputPort("nominal_acceleration", n)
        self.model_port = self.DeclareVectorInputPort("model", n * n + 4 * n)
        self.clearance_port = self.DeclareVectorInputPort("clearance",
                                                          p * (n + CLEARANCE_FIELDS))
        self.path_port = (self.DeclareVectorInputPort("path_state", PATH_STATE_SIZE)
                          if s.scaled_path else None)
        self.margin_port = (self.DeclareVectorInputPort("clearance_margin", p)
                            if s.margin_input else None)
        clearances, arguments, extended, error_gain = filter_constants(n, p, control, s)
        no_path, no_margin = np.zeros(0), np.zeros(p)
        measured = declare_error_memory(self, n, s.control_period, error_gain,
                                        lambda c: self.state_port.Eval(c)[n:],
                                        lambda c: self._result.Eval(c)[3])

        def compute(context):
            error = measured(context)
            path = no_path if self.path_port is None else self.path_port.Eval(context)
            margin = no_margin if self.margin_port is None else self.margin_port.Eval(context)
            return filter_outputs(safety_filter(
                self.state_port.Eval(context), self.model_port.Eval(context),
                self.acceleration_port.Eval(context), self.torque_port.Eval(context),
                self.clearance_port.Eval(context), clearances + margin, path, margin, error,
                *arguments), path, extended)

        self._result = declare_result_cache(self, "filtered", compute)
        self.DeclareVectorOutputPort(
            "torque", n, lambda c, out: out.SetFromVector(self._result.Eval(c)[0]))
        self.DeclareVectorOutputPort(
            "safety_log", LIMITS_LOG_SIZE if extended else LOG_SIZE,
            lambda c, out: out.SetFromVector(self._result.Eval(c)[1]))
        if s.scaled_path:
            self.DeclareVectorOutputPort(
                "path_acceleration", 1,
                lambda c, out: out.SetFromVector(self._result.Eval(c)[2]))
