"""The arm's kinematics block: joint screws, tool point, J and J̇, once per state.

Input: plant_state [q; q̇]. Output: chain_kinematics, an abstract
kinematics.ArmKinematics. The task-space controller reads J and J̇ of the tip
(eqs. 8, 11, 13) and the objective block reads the screws, their rates and the
body twists (J_c of eq. 17 and ġ), so forward kinematics runs once per state,
not once per consumer.
"""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import LeafSystem

from lwa4_drake.kinematics import ArmKinematics, ChainKinematics
from lwa4_drake.systems.caching import declare_plant_context_cache, declare_result_cache


class ChainKinematicsSystem(LeafSystem):
    def __init__(self, plant: MultibodyPlant, chain: ChainKinematics) -> None:
        super().__init__()
        nq, n = plant.num_positions(), plant.num_velocities()
        self.state_port = self.DeclareVectorInputPort("plant_state", nq + n)
        plant_context = declare_plant_context_cache(self, plant, self.state_port)

        def compute(context) -> ArmKinematics:
            state = self.state_port.Eval(context)
            return chain.arm_kinematics(plant_context.Eval(context), state[:nq], state[nq:])

        result = declare_result_cache(self, "arm_kinematics", compute)
        self.DeclareAbstractOutputPort(
            "chain_kinematics", AbstractValue.Make(object()).Clone,
            lambda context, output: output.set_value(result.Eval(context)))
