"""The controller as one block: the objective (16)-(18), the law (11)-(13) and the safety filter
in one compiled call a tick (control.runtime: compiled).

The same law as the diagram's NullSpaceObjective, TaskSpaceController and SafetyFilter, built
from the same settings and calling the same kernels (control/compiled/kernels.py), so that the
two runtimes agree to rounding; what it saves is the systems framework between them: three
blocks' port evaluations, caches and Python glue a tick, and the SceneGraph query (a static
sphere's distance is its closed form here). The trajectory source, the person, the observers
and the perception tracker stay the blocks they are and feed it.

Inputs: plant_state [q; q̇], desired_motion [x_d, ẋ_d, ẍ_d]; with moving or perceived obstacles
obstacle_motion (the objective block's); with the disturbance observer disturbance and
load_mass (the controller's); with the filter on a scaled path path_state, and perceived
clearance_margin (the filter's). Outputs: torque, objective (the objective block's vector: the
escape velocity's g, before a plan's pull and the bound on g), controller_log (the
controller's, with the vector the law took); with the filter safety_log and, on a scaled path,
path_acceleration (the filter's). Discrete state: the integral of the task error (K_i > 0) and
the measured acceleration error (safety.limit_error_time_constant), as in the blocks.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from lwa4_drake.common.caching import declare_result_cache
from lwa4_drake.control.compiled.kernels import filtered_tick, nominal_tick
from lwa4_drake.control.law.system import (
    LOG_SIZE_EXTRA,
    ControllerSettings,
    ControllerTick,
    NonlinearTerms,
    declare_integral,
    divergence_event,
    law_constants,
    model_constants,
    unpack_log,
)
from lwa4_drake.control.law.tool_load import ToolLoad
from lwa4_drake.control.objective.guide import PosturePlan
from lwa4_drake.control.objective.system import (
    ObjectiveLayout,
    FROM_DRAKE,
    ObjectiveResult,
    objective_constants,
)
from lwa4_drake.control.objective.weights import DistanceWeight
from lwa4_drake.control.path_scaling import PATH_STATE_SIZE
from lwa4_drake.control.safety.system import (
    LIMITS_LOG_SIZE,
    LOG_SIZE,
    SafetySettings,
    declare_error_memory,
    filter_constants,
    filter_outputs,
)
from lwa4_drake.geometry.critical_points import MOTION_SIZE, DistanceModel, PairTable
from lwa4_drake.robot.kinematics import ChainKinematics


class CompiledTick(NamedTuple):
    torque: np.ndarray
    objective: np.ndarray
    controller_log: np.ndarray
    safety_log: np.ndarray
    path_acceleration: np.ndarray
    qddot: np.ndarray  # the q̈ at τ on the model (the filter's, with the filter)
    status: int  # control.law.kernels's OK, NOT_FINITE or TOO_FAST


class CompiledController(LeafSystem):
    """The objective, the law and the filter of a scene in one block (module docstring)."""

    def __init__(self, plant: MultibodyPlant, chain: ChainKinematics, table: PairTable,
                 q_hold: np.ndarray, settings: ControllerSettings, period: float,
                 weight: DistanceWeight, model: DistanceModel, gain: float, look_ahead: float,
                 safety: SafetySettings | None = None, load: ToolLoad | None = None,
                 plan: PosturePlan | None = None, posture_gain: float = 0.0) -> None:
        """As the blocks take them; `plan` a posture plan the null space follows at the gain
        `posture_gain` (the PostureGuide's) along the scaled path (which the plan needs)."""
        super().__init__()
        self.table, self.settings, self.load = table, settings, load
        n, p = chain.num_joints, table.num_pairs
        self.layout = ObjectiveLayout(n, p)
        self.state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self.motion_port = self.DeclareVectorInputPort("desired_motion", 9)
        self.obstacle_port = self.DeclareVectorInputPort(
            "obstacle_motion", MOTION_SIZE * table.num_motion_rows) \
            if table.num_motion_rows else None
        self.disturbance_port = self.DeclareVectorInputPort("disturbance", n) \
            if settings.disturbance_input else None
        self.load_port = self.DeclareVectorInputPort("load_mass", 1) if load else None
        filtered = safety is not None
        if plan is not None and not (filtered and safety.scaled_path):
            raise ValueError("a posture plan is followed along the scaled path: it needs the "
                             "filter's scaled path")
        self.path_port = self.DeclareVectorInputPort("path_state", PATH_STATE_SIZE) \
            if filtered and safety.scaled_path else None
        self.margin_port = self.DeclareVectorInputPort("clearance_margin", p) \
            if filtered and safety.margin_input else None
        self._gain = self.DeclareNumericParameter(BasicVector([gain]))

        dynamics = model_constants(plant, chain, load)
        full = settings.nonlinear_terms is NonlinearTerms.FULL
        objective = objective_constants(chain, table, weight, model, look_ahead, filtered)
        # every distance the closed form: no pair's is Drake's
        objective = (*objective[:FROM_DRAKE], np.zeros(p, dtype=bool),
                     *objective[FROM_DRAKE + 1:])
        speed_limits, law = settings.speed_limits, law_constants(chain, q_hold, settings)
        if filtered:
            clearances, arguments, extended, error_gain = filter_constants(n, p, settings,
                                                                           safety)
            measured = declare_error_memory(self, n, period, error_gain,
                                            lambda c: self.state_port.Eval(c)[n:],
                                            lambda c: self._tick.Eval(c).qddot)
        no_motion, no_disturbance, no_path, no_margin = (
            table.static_motion, np.zeros(n), np.zeros(0), np.zeros(p))
        with_integral = declare_integral(self, settings, period,
                                         lambda c: self._tick.Eval(c).controller_log[3:6])

        def compute(context) -> CompiledTick:
            state = self.state_port.Eval(context)
            motion = with_integral(context, self.motion_port.Eval(context))
            obstacles = no_motion if self.obstacle_port is None else table.obstacle_motion(
                self.obstacle_port.Eval(context))
            disturbance = no_disturbance if self.disturbance_port is None else \
                self.disturbance_port.Eval(context)
            constants = dynamics(None if load is None else float(self.load_port.Eval(context)[0]))
            gain = context.get_numeric_parameter(self._gain).GetAtIndex(0)
            path = no_path if self.path_port is None else self.path_port.Eval(context)
            pull = no_path if plan is None else plan.pull(state, path, posture_gain)
            if not filtered:
                torque, qddot, log, vector, status = nominal_tick(
                    state, motion, obstacles, gain, disturbance, pull, constants, full,
                    objective, speed_limits, law)
                return CompiledTick(torque, vector, log, no_path, no_path, qddot, status)
            margin = no_margin if self.margin_port is None else self.margin_port.Eval(context)
            log, vector, status, result = filtered_tick(
                state, motion, obstacles, gain, disturbance, pull, constants, full, objective,
                speed_limits, law, clearances, path, margin, measured(context), arguments)
            torque, safety_log, s_ddot, qddot = filter_outputs(result, path, extended)
            return CompiledTick(torque, vector, log, safety_log, s_ddot, qddot, status)

        self._tick = declare_result_cache(self, "compiled_tick", compute)

        def output(name: str, size: int) -> None:
            self.DeclareVectorOutputPort(
                name, size, lambda c, out: out.SetFromVector(getattr(self._tick.Eval(c), name)))

        output("torque", n)
        output("objective", self.layout.size)
        output("controller_log", n + LOG_SIZE_EXTRA + self.layout.size)
        if filtered:
            output("safety_log", LIMITS_LOG_SIZE if extended else LOG_SIZE)
            if safety.scaled_path:
                output("path_acceleration", 1)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._check_divergence)

    def _check_divergence(self, context) -> EventStatus:
        return divergence_event(self, self._tick.Eval(context).status, context.get_time(),
                                self.settings.divergence_speed)

    def set_gain(self, context, gain: float) -> None:
        """Set v_m (exponential) or k (gradient objectives) in this block's `context`."""
        context.get_mutable_numeric_parameter(self._gain).SetAtIndex(0, gain)

    def tick(self, context) -> ControllerTick:
        """The cached tick at `context`: the torque the block outputs (the filter's, with the
        filter), its q̈, the controller's log and the law's status; no model vector."""
        tick = self._tick.Eval(context)
        return ControllerTick(tick.torque, tick.qddot, tick.controller_log, None, tick.status)

    def log(self, context) -> dict[str, np.ndarray]:
        """The controller_log vector at `context`, unpacked."""
        return unpack_log(self._tick.Eval(context).controller_log, self.settings.num_joints)

    def result(self, context) -> ObjectiveResult:
        """The objective vector at `context`, unpacked."""
        return self.layout.result(self._tick.Eval(context).objective)
