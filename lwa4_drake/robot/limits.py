"""An arm's joint limits as its plant has them: the URDF's position range, speeds and
efforts (a continuous joint's range is ±inf)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import MultibodyPlant


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits as loaded from the URDF (rad, rad/s, N·m)."""

    position_lower: np.ndarray
    position_upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


def joint_limits(plant: MultibodyPlant) -> JointLimits:
    return JointLimits(
        position_lower=plant.GetPositionLowerLimits(),
        position_upper=plant.GetPositionUpperLimits(),
        velocity=plant.GetVelocityUpperLimits(),
        effort=plant.GetEffortUpperLimits(),
    )
