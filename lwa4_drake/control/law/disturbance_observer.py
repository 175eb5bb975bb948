"""A disturbance observer: the generalized force the model lacks, from the motion it causes.
What a real arm's controller has against a payload, friction or a mass it does
not know (Ohnishi's disturbance observer; the same estimate drives the collision detection
of De Luca's momentum observer).

The plant obeys M q̈ + C q̇ + g = τ + τ_u, τ_u what the model does not hold. Each control
period h, from the state the controller reads and the torque the plant was last given
(clipped at the efforts, as the plant clips it),

    τ_raw = M (q̇_k − q̇_{k−1}) / h + C q̇_k + g − τ_{k−1},    τ̂ ← τ̂ + (h / T)(τ_raw − τ̂),

a first-order low-pass of time constant T. The controller subtracts τ̂ from its torque
(control/law/system.py), so the plant behaves as the model says up to τ_u − τ̂, and the
safety filter's rows, which assume the model, hold again. τ_raw does not depend on τ̂ (the
compensation is in τ and in the motion alike), so the loop adds no dynamics of its own.

Coulomb friction turns with the sign of q̇, at once; a low-pass estimate turns T late, and
in between it pushes with the joint's new motion by twice the friction. A joint that moves
about zero speed (the base, a wrist) then hunts at tens of reversals a second, and the other
joints' speeds, coupled through M, ride past their limit rows. With a Coulomb time constant
T_c the estimate is split, τ̂ = d + c(q̇) with c(q̇) = −sign(q̇) min(ĉ, M_jj |q̇| / h) (friction
opposes a joint and never reverses it within a period), and each period's residual
r = τ_raw − d − c(q̇_{k−1}) updates both: d ← d + (h/T) r and ĉ ← max(0, ĉ − (h/T_c) r
sign(q̇_{k−1})), except that where c was at its cap the residual says only whether the
friction is smaller, so ĉ may only fall there (else a level that overshot once stays capped,
and d holds its opposite). The output takes c at the velocity the controller reads now, so it
turns with the joint.

What d still misses is what changes within T: viscous friction lags by b (T + h) q̈, which
adds b (T + h) to each joint's inertia (at b = 0.5 N·m·s/rad and T = 5 ms, nearly the LWA4
wrist's own 3.6e-3 kg·m²), and a viscous level fitted beside d learns little, since d follows
any smooth b q̇ first. The safety filter's robot margin covers that rest
(docs/guide/perception.md, "Model error").

A payload is more than a torque: with a time constant T_m the observer also estimates the
mass m̂ of a point load at the tool (control/law/tool_load.py), and computes M, C, g with it,
as the controller and the filter do. Each period the share of d along the load's gravity
force per kilogram G = J_pᵀ g⃗ moves into m̂: Δm = (h/T_m) Gᵀd / GᵀG (m̂ kept in
[0, max_load]), d ← d − Δm G. Measured in docs/guide/perception.md, "Model error".
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, LeafSystem

from lwa4_drake.common.caching import declare_scratch_plant_context
from lwa4_drake.control.law.tool_load import ToolLoad


def coulomb_estimate(qdot: np.ndarray, level: np.ndarray, inertia: np.ndarray,
                     period: float) -> np.ndarray:
    """c(q̇) = −sign(q̇) min(ĉ, M_jj |q̇| / h): a Coulomb level ĉ that opposes each joint and
    never more than stops it within the period."""
    return -np.sign(qdot) * np.minimum(level, inertia * np.abs(qdot) / period)


class DisturbanceObserver(LeafSystem):
    """Inputs plant_state [q; q̇] (as the controller reads it) and applied_torque (the held
    torque); outputs disturbance τ̂ (n) and load_mass m̂ (kg). `effort`: the plant's limits;
    `coulomb_time_constant` T_c > 0 splits off a Coulomb level per joint, and `load` with
    `load_time_constant` T_m > 0 estimates a load at the tool, up to `max_load` (module
    docstring)."""

    def __init__(self, plant: MultibodyPlant, period: float, time_constant: float,
                 effort: np.ndarray, coulomb_time_constant: float = 0.0,
                 load: ToolLoad | None = None, load_time_constant: float = 0.0,
                 max_load: float = np.inf) -> None:
        super().__init__()
        n = plant.num_velocities()
        self.state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self.torque_port = self.DeclareVectorInputPort("applied_torque", n)
        scratch = declare_scratch_plant_context(self, plant)
        gain = min(period / time_constant, 1.0)
        coulomb_gain = min(period / coulomb_time_constant, 1.0) if coulomb_time_constant else 0.0
        load_gain = (min(period / load_time_constant, 1.0)
                     if load is not None and load_time_constant else 0.0)
        # state: [q̇ of the last period, d, ĉ, m̂, whether there was a last period]
        self._size = n
        estimate = self.DeclareDiscreteState(BasicVector(np.zeros(3 * n + 2)))

        def model_context(context):
            """The scratch context at the input state, with the load estimated so far."""
            plant_context = scratch.Eval(context)
            if load_gain:
                load.set_mass(plant_context, context.get_discrete_state_vector()[3 * n])
            plant.SetPositionsAndVelocities(plant_context, self.state_port.Eval(context))
            return plant_context

        def update(context, discrete_state) -> None:
            x = context.get_discrete_state_vector().value()
            qdot, last = self.state_port.Eval(context)[n:], x[:n]
            offset, level, mass = x[n:2 * n].copy(), x[2 * n:3 * n].copy(), x[3 * n]
            if x[-1] > 0.0:
                plant_context = model_context(context)
                M = plant.CalcMassMatrix(plant_context)
                applied = np.clip(self.torque_port.Eval(context), -effort, effort)
                raw = (M @ (qdot - last) / period + plant.CalcBiasTerm(plant_context)
                       - plant.CalcGravityGeneralizedForces(plant_context) - applied)
                residual = raw - offset - coulomb_estimate(last, level, np.diag(M), period)
                offset += gain * residual
                if coulomb_gain:
                    step = -coulomb_gain * residual * np.sign(last)
                    capped = np.diag(M) * np.abs(last) <= level * period
                    step[capped & (step > 0.0)] = 0.0  # a capped level tells only "smaller"
                    level = np.maximum(level + step, 0.0)
                if load_gain:
                    G = load.gravity_per_kg(plant_context)
                    if G @ G > 1e-12:  # else no joint lifts the load: nothing to learn
                        change = float(np.clip(mass + load_gain * (G @ offset) / (G @ G), 0.0,
                                               max_load)) - mass
                        offset -= change * G
                        mass += change
            discrete_state.set_value(np.concatenate([qdot, offset, level, [mass, 1.0]]))

        def disturbance(context, out: BasicVector) -> None:
            x = context.get_discrete_state_vector().value()
            if not coulomb_gain:
                out.SetFromVector(x[n:2 * n])
                return
            M = plant.CalcMassMatrix(model_context(context))
            out.SetFromVector(x[n:2 * n] + coulomb_estimate(
                self.state_port.Eval(context)[n:], x[2 * n:3 * n], np.diag(M), period))

        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, update)
        self.DeclareVectorOutputPort(
            "disturbance", n, disturbance,
            prerequisites_of_calc={self.discrete_state_ticket(estimate)} if not coulomb_gain
            else {self.discrete_state_ticket(estimate),
                  self.input_port_ticket(self.state_port.get_index())})
        self.DeclareVectorOutputPort(
            "load_mass", 1, lambda context, out: out.SetFromVector(
                context.get_discrete_state_vector().value()[3 * n:3 * n + 1]),
            prerequisites_of_calc={self.discrete_state_ticket(estimate)})

    def coulomb_levels(self, context) -> np.ndarray:
        """ĉ (n): the Coulomb level of each joint, as estimated so far."""
        n = self._size
        return context.get_discrete_state_vector().value()[2 * n:3 * n].copy()

    def load_mass(self, context) -> float:
        """m̂ (kg): the load at the tool, as estimated so far."""
        return float(context.get_discrete_state_vector().value()[3 * self._size])
