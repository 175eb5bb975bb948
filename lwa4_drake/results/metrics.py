"""TimeSeries -> the metrics dict written as metrics.json.

Distances are reported in the scenario's distance model ("min_distance_m",
"..._by_pair_m"); collision and initial penetration are always judged on the
exact capsules ("min_capsule_distance_m", "collided", "initial_penetration").
Joint-limit violations are counted, never clipped (SPEC §1).
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.person.contact_monitor import (
    BiteContacts,
    ApproachSpeeds,
    ContactRules,
    approach_speeds,
    monitor_contacts,
)
from lwa4_drake.person.head import HEAD_PARTS
from lwa4_drake.person.motion_source import seated_body
from lwa4_drake.person.separation_monitor import (
    MonitorParameters,
    SeparationMonitor,
    monitor_separation,
    pair_part,
    separation_metrics,
)
from lwa4_drake.results.limit_metrics import limit_metrics
from lwa4_drake.results.path_metrics import path_metrics, settling_time
from lwa4_drake.results.perception_metrics import perception_metrics
from lwa4_drake.results.serving_metrics import bite_samples, serving_metrics
from lwa4_drake.robot.info import drake_version
from lwa4_drake.robot.limits import JointLimits
from lwa4_drake.simulation.diagram import line_displacement
from lwa4_drake.simulation.scenario import Scenario
from lwa4_drake.simulation.timeseries import TimeSeries

#: Metrics about "after 4 s" and "below 0.2 mm" follow the paper's Fig. 12 statement.
SETTLING_TIME_S = 4.0
TRACKING_TOLERANCE_M = 2e-4


def format_mm(value: float | None, digits: int = 2) -> str:
    """A length in metres, shown in millimetres ("n/a" when not measured)."""
    return "n/a" if value is None else f"{1e3 * value:.{digits}f} mm"


def _by_pair(keys: list[str], values: np.ndarray) -> dict[str, float]:
    return {key: float(v) for key, v in zip(keys, values, strict=True)}


def _violations(values: np.ndarray, lower: np.ndarray, upper: np.ndarray, dt: float,
                names: list[str]) -> dict:
    """Per joint (by `names`) with any violation: the largest excess and the time spent
    outside."""
    excess = np.maximum(values - upper, lower - values)
    report = {}
    for j, name in enumerate(names):
        outside = excess[:, j] > 0
        if outside.any():
            report[name] = {"max_excess": float(excess[outside, j].max()),
                            "duration_s": float(outside.sum() * dt)}
    return report


def compute_metrics(series: TimeSeries, scenario: Scenario, limits: JointLimits,
                    separation: SeparationMonitor | None = None) -> dict:
    """The run's metrics; with a person, `separation` is person_separation's result (computed
    here if not given)."""
    t = series.t
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    error = np.linalg.norm(series.task_error, axis=1)
    after = t >= SETTLING_TIME_S
    has_pairs = series.distances.size > 0
    capsule = series.capsule_distances
    collided = bool(has_pairs and (capsule < 0).any())
    status = series.status if series.status != "ok" else ("collided" if collided else "ok")
    names = scenario.arm.joint_names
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
            "position": _violations(series.q, limits.position_lower, limits.position_upper, dt,
                                    names),
            "velocity": _violations(series.qdot, -limits.velocity, limits.velocity, dt, names),
            "effort": _violations(series.torque, -limits.effort, limits.effort, dt, names),
        },
        "drake_version": drake_version(),
    }
    metrics |= limit_metrics(series, limits, names)
    metrics |= path_metrics(series, scenario, line_displacement(scenario, series.x_desired[0])
                            if t.size else np.zeros(3))
    if scenario.safety.enabled:
        metrics |= safety_metrics(series, error, dt)
    if has_pairs and series.pair_clearances.size:  # d − d_s: the filter's d_s (DiffIK: its
        margin = capsule - series.pair_clearances  # safety distance), whether it ran or not
        metrics["min_clearance_margin_m"] = float(margin.min())
    if series.perception.size:
        metrics["perception"] = perception_metrics(series, scenario.safety.activation_distance,
                                                   dt)
    if scenario.person.enabled:
        metrics["person"] = person_metrics(
            series, scenario, dt, separation or person_separation(series, scenario))
    return metrics


def task_yields(safety_log: np.ndarray) -> np.ndarray:
    """(T,) whether the filter changed the task at each sample: stages 2 and 3, and stages 4
    and 6 where |J Δq̈| > 0 (control/safety/system.py's log)."""
    if not safety_log.size:
        return np.zeros(0, dtype=bool)
    stage, task_change = safety_log[:, 0], safety_log[:, 2]
    return (stage == 2) | (stage == 3) | (((stage == 4) | (stage == 6)) & (task_change > 0))


def safety_metrics(series: TimeSeries, error: np.ndarray, dt: float) -> dict:
    """The safety filter's activity (control/safety/system.py log: stage, rows, |JΔq̈|, least h,
    unreachable rows). An infeasible step is one where no stage held every row, or where a
    violated row no joint can change was left out.

    max_task_deviation_from_nominal_m is the largest task error |x_d − x| from the
    first sample where the task yielded on (0 when it never yielded). Samples without a
    log (NaN: a controller process killed before it saved its own, hardware/over_lcm.py)
    are left out, and `safety_logged_s` says how much was logged.
    """
    logged = series.safety[np.isfinite(series.safety).all(axis=1)] if series.safety.size \
        else np.zeros((0, 5))
    stage = logged[:, 0]
    yielded = np.flatnonzero(task_yields(series.safety))
    return {
        "safety_active_s": float((stage > 0).sum() * dt),
        "safety_rows_max": int(logged[:, 1].max()) if stage.size else 0,
        "safety_task_yield_s": float(yielded.size * dt),
        "max_task_deviation_from_nominal_m": float(error[yielded[0]:].max())
        if yielded.size else 0.0,
        "safety_infeasible_steps": int(((stage >= 4) | (logged[:, 4] > 0)).sum()),
        **({"safety_logged_s": float(stage.size * dt)}
           if stage.size < series.safety.shape[0] else {}),
    }



#: The spoon is at its target, the path's end, within this distance (m).
SPOON_TOLERANCE_M = 2e-3


def person_metrics(series: TimeSeries, scenario: Scenario, dt: float,
                   separation: SeparationMonitor) -> dict:
    """The seated person's run: per body part the least distance to any link and the least
    margin to its clearance, the spoon at the mouth, the bite (results/serving_metrics.py),
    the ISO/TS 15066 power-and-force monitor (person/contact_monitor.py) and its
    separation monitor.

    The spoon's target is the farthest point of the desired path; its wait is the samples
    where x_d stays there. If the spoon is not within SPOON_TOLERANCE_M of it at some time
    of the wait, `spoon.why_not` says what was in the way.
    """
    moving, keys = series.body_part_pairs, series.body_part_keys
    capsule = series.capsule_distances[:, moving]
    margin = capsule - series.pair_clearances[moving]
    parts = {}
    for k, key in enumerate(keys):
        part = pair_part(key)
        entry = parts.setdefault(part, {"min_distance_m": np.inf, "min_clearance_margin_m": np.inf,
                                        "nearest_link": ""})
        if capsule[:, k].min() < entry["min_distance_m"]:
            entry["min_distance_m"] = float(capsule[:, k].min())
            entry["nearest_link"] = key.split("/")[0]
        entry["min_clearance_margin_m"] = min(entry["min_clearance_margin_m"],
                                              float(margin[:, k].min()))
    taking = bite_samples(series, scenario)
    return {"parts": parts, "spoon": spoon_metrics(series, keys, capsule, dt),
            "serving": serving_metrics(series, scenario, dt, taking),
            "contact_monitor": monitor_contacts(
                series.t, series.q, capsule, series.distance_rates[:, moving],
                series.obstacle_rates[:, moving], series.critical_points[:, moving],
                series.directions[:, moving], keys, series.pair_clearances[moving],
                part_radii(scenario, keys), contact_rules(scenario), scenario.arm,
                BiteContacts(taking, scenario.arm.tool_link, frozenset(HEAD_PARTS))),
            "separation_monitor": separation_metrics(separation)}


def part_radii(scenario: Scenario, keys) -> np.ndarray:
    """The radius of each pair's body part (m), keys "link{k}/{part}"."""
    radius = {part.name: part.radius for part in seated_body(scenario.person).parts}
    return np.array([radius[pair_part(key)] for key in keys])


def contact_rules(scenario: Scenario) -> ContactRules:
    """The ISO/TS 15066 power-and-force rules a run is judged by (whether or not its filter
    applied them): the scenario's safety.pfl_* settings and activation distance."""
    f = scenario.safety
    return ContactRules(f.pfl_transient, f.pfl_face_speed, f.activation_distance)


def person_approach_speeds(series: TimeSeries, scenario: Scenario) -> ApproachSpeeds:
    """The robot's speed towards each body part against its ISO/TS 15066 limit (a figure's)."""
    moving = series.body_part_pairs
    return approach_speeds(
        series.t, series.q, series.capsule_distances[:, moving],
        series.distance_rates[:, moving], series.obstacle_rates[:, moving],
        series.critical_points[:, moving], series.directions[:, moving],
        series.body_part_keys, series.pair_clearances[moving], contact_rules(scenario),
        scenario.arm)


def person_separation(series: TimeSeries, scenario: Scenario) -> SeparationMonitor:
    """The ISO/TS 15066 monitor over the run's (link, body part) pairs: the robot's directed
    speed is −û·v_c = −(ḋ + û·v_o), the part's û·v_o."""
    moving = series.body_part_pairs
    return monitor_separation(
        series.t, series.q, series.qdot, series.capsule_distances[:, moving],
        -(series.distance_rates[:, moving] + series.obstacle_rates[:, moving]),
        series.obstacle_rates[:, moving], series.body_part_keys, monitor_parameters(scenario),
        scenario.arm.plant)


def monitor_parameters(scenario: Scenario) -> MonitorParameters:
    m = scenario.person.monitor
    return MonitorParameters(reaction_time=m.reaction_time, human_speed=m.human_speed,
                             intrusion_distance=m.intrusion_distance,
                             human_uncertainty=m.human_uncertainty,
                             robot_uncertainty=m.robot_uncertainty)


def spoon_metrics(series: TimeSeries, keys: list[str], capsule: np.ndarray, dt: float) -> dict:
    """The tip at the far end of its path (the spoon at the mouth), see person_metrics."""
    if not series.t.size:
        return {}
    x_d = series.x_desired
    target = x_d[np.argmax(np.linalg.norm(x_d - x_d[0], axis=1))]
    wait = np.flatnonzero(np.linalg.norm(x_d - target, axis=1) < 1e-9)
    if not wait.size:
        return {"target": target.tolist(), "reached": False, "why_not": "the run ended before "
                "the path reached its target"}
    error = np.linalg.norm(series.tip_position[wait] - target, axis=1)
    result = {"target": target.tolist(), "arrival_time_s": float(series.t[wait[0]]),
              "arrival_error_m": float(error[0]), "max_error_during_wait_m": float(error.max()),
              "time_within_tolerance_s": float((error <= SPOON_TOLERANCE_M).sum() * dt),
              "reached": bool(error.min() <= SPOON_TOLERANCE_M)}
    if error.max() > SPOON_TOLERANCE_M:
        worst = wait[int(np.argmax(error))]
        k = int(np.argmin(capsule[worst])) if capsule.size else None
        yielded = series.safety.size and task_yields(series.safety)[worst]
        result["why_not"] = (
            f"at t = {series.t[worst]:.2f} s the spoon is {1e3 * error.max():.1f} mm off: "
            + ("the safety filter made the task yield, " if yielded else "")
            + (f"{keys[k]} at {1e3 * capsule[worst, k]:.1f} mm" if k is not None else "")
            + (" (the person is in the way)" if yielded else ""))
    return result
