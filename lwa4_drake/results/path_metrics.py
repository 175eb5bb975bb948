"""How the task went along its path: distance from the path curve whatever the
timing, whether and when the tip arrived, the delay against the nominal schedule, and what
path-speed scaling did (control/path_scaling.py)."""

from __future__ import annotations

import numpy as np

from lwa4_drake.control.path_scaling import ARRIVAL_TOLERANCE_M
from lwa4_drake.control.safety.system import DELTA_S_COLUMN
from lwa4_drake.control.trajectory import TrapezoidalProfile
from lwa4_drake.simulation.scenario import AXES, Scenario
from lwa4_drake.simulation.timeseries import TimeSeries

#: The tip has arrived when it is this close to the path's end (m) and stays.
COMPLETION_TOLERANCE_M = 1e-3
#: min_path_speed_ratio looks where the nominal path speed is at least this part of the peak.
SPEED_RATIO_FLOOR = 0.5


def distance_to_segment(points: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """(T,) distance of each point to the segment [start, end]."""
    axis = end - start
    length_sq = float(axis @ axis)
    fraction = np.zeros(len(points)) if length_sq == 0 else np.clip(
        (points - start) @ axis / length_sq, 0.0, 1.0)
    return np.linalg.norm(points - (start + fraction[:, None] * axis), axis=1)


def settling_time(t: np.ndarray, error: np.ndarray, tolerance: float) -> float | None:
    """The first sample time from which `error` stays below `tolerance` (None: never): the
    tracking error's settling, the tip's arrival."""
    above = np.flatnonzero(error >= tolerance)
    if above.size == 0:
        return float(t[0]) if t.size else None
    return float(t[above[-1] + 1]) if above[-1] + 1 < t.size else None


def nominal_speed(s: np.ndarray, length: float, peak_speed: float, acceleration: float
                  ) -> np.ndarray:
    """The trapezoid's path speed at arc length s of a leg (s taken modulo the leg)."""
    leg = np.where(s > length, s - length, s)
    return np.minimum(peak_speed, np.sqrt(2.0 * acceleration * np.clip(
        np.minimum(leg, length - leg), 0.0, None)))


def path_metrics(series: TimeSeries, scenario: Scenario, displacement: np.ndarray) -> dict:
    """max_path_error_m, completed, completion_time_s, delay_s (on the task's axes); with a
    scaled path also time_scaling_active_s, min_path_speed_ratio and max_back_off_m; with a
    posture plan posture_plan_end_m and posture_plan_complete."""
    # the task's own axes only (control.task_axes): an axis the law leaves free is no error
    axes = [AXES.index(axis) for axis in sorted(scenario.control.task_axes, key=AXES.index)]
    t, tip, traj = series.t, series.tip_position[:, axes], scenario.trajectory
    if t.size == 0:
        return {"max_path_error_m": None, "completed": False, "completion_time_s": None,
                "delay_s": None}
    start = series.x_desired[0, axes]
    far = start + displacement[axes]
    length = float(np.linalg.norm(displacement))
    profile = TrapezoidalProfile(length, traj.peak_speed, traj.acceleration)
    leg = profile.duration
    returns = traj.return_after is not None and length > 0
    # the schedule's own arrival by the same test: within the tolerance of the end
    within = 0.0 if length <= COMPLETION_TOLERANCE_M else float(
        np.sqrt(2.0 * COMPLETION_TOLERANCE_M / traj.acceleration))
    nominal_end = traj.start_time + leg + ((traj.return_after + leg) if returns else 0.0) \
        - min(within, profile.ramp_time)
    final = start if returns else far
    completion = settling_time(t, np.linalg.norm(tip - final, axis=1), COMPLETION_TOLERANCE_M)
    if returns and completion is not None:  # it must have been to the far end first
        visited = np.flatnonzero(np.linalg.norm(tip - far, axis=1) <= COMPLETION_TOLERANCE_M)
        if visited.size == 0 or t[visited[0]] > completion:
            completion = None
    metrics = {
        "max_path_error_m": float(distance_to_segment(tip, start, far).max()),
        "completed": completion is not None,
        "completion_time_s": completion,
        "delay_s": None if completion is None else max(0.0, completion - nominal_end),
    }
    if series.path.size:
        dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
        s, s_dot = series.path[:, 0], series.path[:, 1]
        changed = series.safety[:, DELTA_S_COLUMN] != 0 \
            if series.safety.shape[1] > DELTA_S_COLUMN else np.zeros(t.size, bool)
        reference = nominal_speed(s, length, traj.peak_speed, traj.acceleration)
        judged = (reference >= SPEED_RATIO_FLOOR * traj.peak_speed) & (t >= traj.start_time)
        metrics |= {
            "time_scaling_active_s": float(changed.sum() * dt),
            "min_path_speed_ratio": float((s_dot[judged] / reference[judged]).min())
            if judged.any() else None,
            "max_back_off_m": float((np.maximum.accumulate(s) - s).max()),
        }
    if series.posture_plan.size:  # how far the plan reached (simulation/posture_plan.py)
        planned = float(series.posture_plan[-1, 0])
        metrics |= {"posture_plan_end_m": planned,
                    "posture_plan_complete": planned >= length - ARRIVAL_TOLERANCE_M}
    return metrics
