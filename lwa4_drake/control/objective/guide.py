"""The posture plan as the null-space objective: g pulls the self-motion along q*(s).

    g_plan = q*′(s) ṡ + K_q (q*(s) − q),   ġ_plan = q*′(s) s̈_nom + K_q (q*′(s) ṡ − q̇)

(q*″ = 0 on the plan's linear segments), in place of the objective block's g and ġ (the
escape velocity (18), balanced between two spheres, is what the plan is made to replace;
the law (12)-(13) takes any g, and P keeps the pull out of the task). Past the plan's end
(a plan of one point) the objective's own g passes. s, ṡ and s̈_nom come from the path
block's path_state, which depends on its state and the time only, so the guide adds no
algebraic loop. The plan itself is made before the run (simulation/posture_plan.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from pydrake.systems.framework import LeafSystem

from lwa4_drake.control.path_scaling import PATH_STATE_SIZE, segment

#: The plan's joint rates, as a fraction of the URDF's speeds, that the path speed allows.
SPEED_FRACTION = 0.9


@dataclass(frozen=True)
class PosturePlan:
    """q*(s) at arc lengths `arc` (m, from 0), postures (K, n) rad; margins: the clearance
    above d_s that each posture was asked to keep (m; q0's own for the first); complete: it
    reaches the path's end."""

    arc: np.ndarray
    postures: np.ndarray
    margins: np.ndarray
    complete: bool

    @cached_property
    def rates(self) -> np.ndarray:
        """(K − 1, n) dq*/ds on each segment."""
        return np.diff(self.postures, axis=0) / np.diff(self.arc)[:, None]

    def at(self, s: float) -> tuple[np.ndarray, np.ndarray] | None:
        """(q*(s), dq*/ds) by linear interpolation, or None past the plan's end."""
        if s > self.arc[-1] or self.arc.size < 2:
            return None
        k = segment(self.arc, s)
        return self.postures[k] + (max(s, 0.0) - self.arc[k]) * self.rates[k], self.rates[k]

    def pull(self, state: np.ndarray, path: np.ndarray, gain: float) -> np.ndarray:
        """[g_plan, ġ_plan] (2n) at the state [q; q̇] and the path_state, gain K_q (1/s); empty
        past the plan's end (module docstring)."""
        target = self.at(path[0])
        if target is None:
            return np.zeros(0)
        n = state.size // 2
        s_dot, s_ddot = path[1], path[2]
        q_star, rate = target
        return np.concatenate((rate * s_dot + gain * (q_star - state[:n]),
                               rate * s_ddot + gain * (rate * s_dot - state[n:])))

    def speed_cap(self, joint_speeds: np.ndarray) -> np.ndarray:
        """ṡ's cap on each segment (m/s): SPEED_FRACTION of the joint speeds over |dq*/ds|."""
        rates = np.maximum(np.abs(self.rates), 1e-12)
        return (SPEED_FRACTION * joint_speeds / rates).min(axis=1)


class PostureGuide(LeafSystem):
    """Inputs objective (the objective block's vector, its first 2n entries g and ġ),
    plant_state [q; q̇], path_state (control/path_scaling.py); output objective, the same
    vector with the plan's pull (gain K_q, 1/s) as its g and ġ."""

    def __init__(self, plan: PosturePlan, gain: float, objective_size: int) -> None:
        super().__init__()
        n = plan.postures.shape[1]
        self.plan = plan
        self.objective_port = self.DeclareVectorInputPort("objective", objective_size)
        self.state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self.path_port = self.DeclareVectorInputPort("path_state", PATH_STATE_SIZE)

        def calc(context, out) -> None:
            values = self.objective_port.Eval(context).copy()
            pull = plan.pull(self.state_port.Eval(context), self.path_port.Eval(context), gain)
            if pull.size:
                values[:2 * n] = pull
            out.SetFromVector(values)

        self.DeclareVectorOutputPort("objective", objective_size, calc)
