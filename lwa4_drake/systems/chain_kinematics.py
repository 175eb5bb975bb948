"""The arm's kinematics block: joint screws, tool point, J and J̇, once per state.

Input: plant_state [q; q̇]. Output: chain_kinematics, an abstract ArmKinematics.
The task-space controller reads J and J̇ of the tip (eqs. 8, 11, 13) and the
objective block reads the screws and their rates (J_c of eq. 17 and ġ), so
forward kinematics runs once per state, not once per consumer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import LeafSystem

from lwa4_drake.kinematics import ChainKinematics, JointScrews, moving_mask
from lwa4_drake.systems.caching import declare_plant_context_cache, declare_result_cache


@dataclass(frozen=True)
class ArmKinematics:
    """Everything kinematic at one state [q; q̇]."""

    q: np.ndarray
    qdot: np.ndarray
    screws: JointScrews  # [z_j, m_j] of the joints
    screw_rates: JointScrews  # [ż_j, ṁ_j]
    tip: np.ndarray  # (3,) tool point
    J: np.ndarray  # (3, n) tool Jacobian
    J_dot: np.ndarray  # (3, n) its rate


class ChainKinematicsSystem(LeafSystem):
    def __init__(self, plant: MultibodyPlant, chain: ChainKinematics) -> None:
        super().__init__()
        nq, n = plant.num_positions(), plant.num_velocities()
        self.state_port = self.DeclareVectorInputPort("plant_state", nq + n)
        plant_context = declare_plant_context_cache(self, plant, self.state_port)
        tip_mask = moving_mask(np.array([n]), n)

        def compute(context) -> ArmKinematics:
            state = self.state_port.Eval(context)
            q, qdot = state[:nq], state[nq:]
            screws, tip, J = chain.tool_kinematics(plant_context.Eval(context))
            rates = screws.rates(qdot)
            J_dot = screws.jacobian_rates(tip[None], J[None], tip_mask, qdot, rates)[0]
            return ArmKinematics(q, qdot, screws, rates, tip, J, J_dot)

        result = declare_result_cache(self, "arm_kinematics", compute)
        self.DeclareAbstractOutputPort(
            "chain_kinematics", AbstractValue.Make(object()).Clone,
            lambda context, output: output.set_value(result.Eval(context)))
