"""The station's actuation: the controller's command, or the station's protective stop.

The stop is a controlled one (ISO 10218-1 §5.5.3's protective stop, stop category 2 of
IEC 60204-1: power stays on): gravity compensated, the joints damped through the arm's
inertia, the sum clipped to the joints' efforts, τ = clip(−τ_g(q) − M(q) q̇ / T_d, ±effort):
unclipped, every joint's speed decays as exp(−t / T_d). Through M, not a diagonal D: a
wrist's inertia is 10⁴ times the shoulder's, and a damping fit for one is stiff for the
other's integration step.

Inputs: state [q; q̇], command τ (held between commands), stop (1: stopped).
Output: torque, for the plant's actuation.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import LeafSystem

from lwa4_drake.common.caching import declare_scratch_plant_context
from lwa4_drake.robot.limits import joint_limits

#: T_d (s): the stop's time constant; ten of them fit in 0.5 s, so the arm is still
#: within half a second of the stop.
STOP_TIME_CONSTANT_S = 0.05


class StationActuation(LeafSystem):
    def __init__(self, plant: MultibodyPlant) -> None:
        super().__init__()
        n = plant.num_velocities()
        limits = joint_limits(plant)
        self.effort = limits.effort
        self.state_port = self.DeclareVectorInputPort("state", 2 * n)
        self.command_port = self.DeclareVectorInputPort("command", n)
        self.stop_port = self.DeclareVectorInputPort("stop", 1)
        scratch = declare_scratch_plant_context(self, plant)

        def torque(context, output) -> None:
            if self.stop_port.Eval(context)[0] < 0.5:
                output.SetFromVector(self.command_port.Eval(context))
                return
            state = self.state_port.Eval(context)
            plant_context = scratch.Eval(context)
            plant.SetPositionsAndVelocities(plant_context, state)
            stop = -plant.CalcGravityGeneralizedForces(plant_context) - plant.CalcMassMatrix(
                plant_context) @ state[n:] / STOP_TIME_CONSTANT_S
            output.SetFromVector(np.clip(stop, -self.effort, self.effort))

        self.DeclareVectorOutputPort("torque", n, torque)
