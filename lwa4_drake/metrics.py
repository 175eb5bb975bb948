"""TimeSeries -> the metrics dict written as metrics.json.

Distances are reported in the scenario's distance model ("min_distance_m",
"..._by_pair_m"); collision and initial penetration are always judged on the
exact capsules ("min_capsule_distance_m", "collided", "initial_penetration").
Joint-limit violations are counted, never clipped (SPEC §1).
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.info import drake_version
from lwa4_drake.robot import JOINT_NAMES, JointLimits
from lwa4_drake.scenario import Scenario
from lwa4_drake.simulate import TimeSeries

#: Metrics about "after 4 s" and "below 0.2 mm" follow the paper's Fig. 12 statement.
SETTLING_TIME_S = 4.0
TRACKING_TOLERANCE_M = 2e-4


def format_mm(value: float | None, digits: int = 2) -> str:
    """A length in metres, shown in millimetres ("n/a" when not measured)."""
    return "n/a" if value is None else f"{1e3 * value:.{digits}f} mm"


def _by_pair(keys: list[str], values: np.ndarray) -> dict[str, float]:
    return {key: float(v) for key, v in zip(keys, values, strict=True)}


def _violations(values: np.ndarray, lower: np.ndarray, upper: np.ndarray, dt: float) -> dict:
    """Per joint with any violation: the largest excess and the time spent outside."""
    excess = np.maximum(values - upper, lower - values)
    report = {}
    for j, name in enumerate(JOINT_NAMES):
        outside = excess[:, j] > 0
        if outside.any():
            report[name] = {"max_excess": float(excess[outside, j].max()),
                            "duration_s": float(outside.sum() * dt)}
    return report


def settling_time(t: np.ndarray, error: np.ndarray, tolerance: float) -> float | None:
    """The first sample time from which `error` stays below `tolerance` (None: never)."""
    above = np.flatnonzero(error >= tolerance)
    if above.size == 0:
        return float(t[0]) if t.size else None
    return float(t[above[-1] + 1]) if above[-1] + 1 < t.size else None


def compute_metrics(series: TimeSeries, scenario: Scenario, limits: JointLimits) -> dict:
    t = series.t
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    error = np.linalg.norm(series.task_error, axis=1)
    after = t >= SETTLING_TIME_S
    has_pairs = series.distances.size > 0
    capsule = series.capsule_distances
    collided = bool(has_pairs and (capsule < 0).any())
    status = series.status if series.status != "ok" else ("collided" if collided else "ok")
    metrics = {
        "scenario": scenario.name,
        "status": status,
        "message": series.message,
        "objective": scenario.avoidance.objective,
        "distance_model": scenario.avoidance.distance_model,
        "escape_velocity": scenario.avoidance.escape_velocity,
        "objective_gain": series.objective_gain,
        "sim_time_s": float(t[-1]) if t.size else 0.0,
        "wall_time_s": series.wall_time_s,
        "max_tracking_error_m": float(error.max()) if t.size else None,
        "max_tracking_error_after_4s_m": float(error[after].max()) if after.any() else None,
        "final_tracking_error_m": float(error[-1]) if t.size else None,
        "tracking_settling_time_s": settling_time(t, error, TRACKING_TOLERANCE_M),
        "min_distance_m": float(series.distances.min()) if has_pairs else None,
        "min_capsule_distance_m": float(capsule.min()) if has_pairs else None,
        "min_distance_by_pair_m": _by_pair(series.pair_keys, series.distances.min(axis=0))
        if has_pairs else {},
        "time_of_min_distance_by_pair_s": _by_pair(
            series.pair_keys, t[series.distances.argmin(axis=0)]) if has_pairs else {},
        "initial_distance_by_pair_m": _by_pair(series.pair_keys, series.distances[0])
        if has_pairs else {},
        "final_distance_by_pair_m": _by_pair(series.pair_keys, series.distances[-1])
        if has_pairs else {},
        "collided": collided,
        "initial_penetration": bool(has_pairs and (capsule[0] <= 0).any()),
        "max_null_space_error": float(np.linalg.norm(series.null_space_error, axis=1).max())
        if t.size else None,
        "max_joint_speed_rad_s": float(np.abs(series.qdot).max()) if t.size else None,
        "max_abs_torque_nm": float(np.abs(series.torque).max()) if t.size else None,
        "damping_active_s": float((series.damping > 0).sum() * dt),
        "joint_limit_violations": {
            "position": _violations(series.q, limits.position_lower, limits.position_upper, dt),
            "velocity": _violations(series.qdot, -limits.velocity, limits.velocity, dt),
            "effort": _violations(series.torque, -limits.effort, limits.effort, dt),
        },
        "drake_version": drake_version(),
    }
    if scenario.safety.enabled:
        metrics |= safety_metrics(series, error, dt)
    return metrics


def safety_metrics(series: TimeSeries, error: np.ndarray, dt: float) -> dict:
    """The safety filter's activity (systems/safety_filter.py log: stage, rows, |JΔq̈|, least h,
    unreachable rows). An infeasible step is one where no stage held every row, or where a
    violated row no joint can change was left out.

    max_task_deviation_from_nominal_m is the largest task error |x_d − x| from the
    first sample where the task yielded on (0 when it never yielded).
    """
    stage = series.safety[:, 0] if series.safety.size else np.zeros(0)
    yielded = np.flatnonzero((stage == 2) | (stage == 3))
    return {
        "safety_active_s": float((stage > 0).sum() * dt),
        "safety_rows_max": int(series.safety[:, 1].max()) if stage.size else 0,
        "safety_task_yield_s": float(yielded.size * dt),
        "max_task_deviation_from_nominal_m": float(error[yielded[0]:].max())
        if yielded.size else 0.0,
        "safety_infeasible_steps": int(((stage == 4) | (series.safety[:, 4] > 0)).sum())
        if stage.size else 0,
    }
