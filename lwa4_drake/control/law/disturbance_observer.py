"""A disturbance observer: the generalized force the model lacks, from the motion it causes
(issue 21). What a real arm's controller has against a payload, friction or a mass it does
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
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, LeafSystem

from lwa4_drake.common.caching import declare_scratch_plant_context


class DisturbanceObserver(LeafSystem):
    """Inputs plant_state [q; q̇] (as the controller reads it) and applied_torque (the held
    torque); output disturbance τ̂ (n), held between periods. `effort`: the plant's limits."""

    def __init__(self, plant: MultibodyPlant, period: float, time_constant: float,
                 effort: np.ndarray) -> None:
        super().__init__()
        n = plant.num_velocities()
        self.state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self.torque_port = self.DeclareVectorInputPort("applied_torque", n)
        scratch = declare_scratch_plant_context(self, plant)
        gain = min(period / time_constant, 1.0)
        # state: [q̇ of the last period, τ̂, whether there was a last period]
        estimate = self.DeclareDiscreteState(BasicVector(np.zeros(2 * n + 1)))

        def update(context, discrete_state) -> None:
            x = context.get_discrete_state_vector().value()
            state = self.state_port.Eval(context)
            qdot = state[n:]
            disturbance = x[n:2 * n].copy()
            if x[-1] > 0.0:
                plant_context = scratch.Eval(context)
                plant.SetPositionsAndVelocities(plant_context, state)
                applied = np.clip(self.torque_port.Eval(context), -effort, effort)
                raw = (plant.CalcMassMatrix(plant_context) @ (qdot - x[:n]) / period
                       + plant.CalcBiasTerm(plant_context)
                       - plant.CalcGravityGeneralizedForces(plant_context) - applied)
                disturbance += gain * (raw - disturbance)
            discrete_state.set_value(np.concatenate([qdot, disturbance, [1.0]]))

        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, update)
        self.DeclareVectorOutputPort(
            "disturbance", n, lambda context, out: out.SetFromVector(
                context.get_discrete_state_vector().value()[n:2 * n]),
            prerequisites_of_calc={self.discrete_state_ticket(estimate)})
