"""Whether a run stayed within the arm's real limits: the URDF's joint speeds,
position ranges and efforts, with the tolerances a safety claim is judged by. A joint
without a position range (continuous: the Gen3's 1, 3, 5, 7) has no position margin."""

from __future__ import annotations

import numpy as np

from lwa4_drake.robot.limits import JointLimits
from lwa4_drake.simulation.timeseries import TimeSeries

#: A joint may pass its URDF speed by this fraction (the 1 ms hold's overshoot) ...
SPEED_TOLERANCE = 0.01
#: ... and its position range by this much (rad).
POSITION_TOLERANCE_RAD = 0.01
#: A commanded torque beyond the effort by more than this (N·m) is one the drives clip.
EFFORT_TOLERANCE_NM = 1e-9


def limit_metrics(series: TimeSeries, limits: JointLimits, names: list[str]) -> dict:
    """within_limits, max_joint_speed_ratio (max |q̇ᵢ|/vᵢ), min_position_limit_margin_rad
    (negative: beyond the range; over the joints with a range, None if none has),
    position_limit_margin_by_joint_rad (per joint of `names`: its margin or "continuous"),
    max_effort_ratio (max |τᵢ|/τ_maxᵢ)."""
    if series.t.size == 0:
        return {"within_limits": None, "max_joint_speed_ratio": None,
                "min_position_limit_margin_rad": None,
                "position_limit_margin_by_joint_rad": {}, "max_effort_ratio": None}
    speed_ratio = float((np.abs(series.qdot) / limits.velocity).max())
    ranged = np.isfinite(limits.position_lower) | np.isfinite(limits.position_upper)
    margins = np.minimum(series.q - limits.position_lower,
                         limits.position_upper - series.q).min(axis=0)
    margin = float(margins[ranged].min()) if ranged.any() else None
    effort_excess = float((np.abs(series.torque) - limits.effort).max())
    return {
        "within_limits": bool(speed_ratio <= 1.0 + SPEED_TOLERANCE
                              and (margin is None or margin >= -POSITION_TOLERANCE_RAD)
                              and effort_excess <= EFFORT_TOLERANCE_NM),
        "max_joint_speed_ratio": speed_ratio,
        "min_position_limit_margin_rad": margin,
        "position_limit_margin_by_joint_rad": {
            name: float(value) if finite else "continuous"
            for name, value, finite in zip(names, margins, ranged, strict=True)},
        "max_effort_ratio": float((np.abs(series.torque) / limits.effort).max()),
    }
