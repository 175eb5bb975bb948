"""Whether the meal was served: the bite delivered to the mouth where it is, and
what the schedule gave up for it (waits, back-offs), not the path error.

Delivered means that the spoon reached its standoff, as in outside-mouth transfer: the bite
is delivered at the first sample, within person.bite_time_budget of the path's start, where
the spoon has arrived (person/bite_transfer.py: the tool point within 7.5 mm of the standoff
point of the mouth where it is, the mouth still); the delay is against the unhindered
schedule's arrival within the same 7.5 mm. With person.take_bite, `bite` says when he
leaned in (the logged pose leaves his own motion's), how near his lips came to the tool
point and how far the tool gave way before the path's return. A wait is an interval in which the scaled path
stands or backs off (ṡ < WAIT_SPEED_M_S) away from its ends, after the path's start: the
schedule giving way to the person (control/path_scaling.py); the designed wait at the mouth
is not one.
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.common.runs import true_runs
from lwa4_drake.control.path_scaling import (
    SCHEDULED_S_INDEX,
    ScaledPath,
    advance,
)
from lwa4_drake.person.bite_transfer import SPOON_ARRIVAL_M, spoon_arrived
from lwa4_drake.person.body import POSE_NAMES
from lwa4_drake.person.motion_source import person_and_motion, seated_body, take_bite
from lwa4_drake.simulation.diagram import scaled_path, spoon_target
from lwa4_drake.simulation.scenario import Scenario
from lwa4_drake.simulation.timeseries import TimeSeries

#: The path stands when slower than this (m/s).
WAIT_SPEED_M_S = 1e-3
#: Samples farther than this from the neutral mouth's standoff point (m) are not looked at.
SEARCH_RADIUS_M = 0.1


def serving_metrics(series: TimeSeries, scenario: Scenario, dt: float,
                    taking: np.ndarray | None = None) -> dict:
    """delivered, delivered_at_s, time_to_deliver_s (from the path's start), delivery_delay_s
    (against the unhindered schedule), the budget, the waits (count, total time) and the
    bite; `taking`: bite_samples, when the caller has them."""
    t, tip = series.t, series.tip_position
    start = scenario.trajectory.start_time
    budget = start + scenario.person.bite_time_budget
    result: dict = {"bite_time_budget_s": scenario.person.bite_time_budget}
    n = len(POSE_NAMES)
    near = np.flatnonzero((np.linalg.norm(tip - spoon_target(scenario), axis=1)
                           <= SEARCH_RADIUS_M) & (t <= budget))
    delivered_at = None
    if near.size and series.person_pose.size:
        body, standoff = seated_body(scenario.person), scenario.person.spoon_standoff
        for i in near:
            if spoon_arrived(body, series.person_pose[i, :n], series.person_pose[i, n:],
                             standoff, tip[i]):
                delivered_at = float(t[i])
                break
    path = scaled_path(scenario, series.x_desired[0])
    unhindered = unhindered_arrival(path, scenario)
    result |= {
        "delivered": delivered_at is not None,
        "delivered_at_s": delivered_at,
        "time_to_deliver_s": None if delivered_at is None else delivered_at - start,
        "unhindered_arrival_s": unhindered,
        "delivery_delay_s": None if delivered_at is None else max(0.0, delivered_at - unhindered),
    }
    if series.path.size:
        s, s_dot = series.path[:, 0], series.path[:, 1]
        away_from_ends = ((s > 1e-3) | (series.path[:, SCHEDULED_S_INDEX] > 1e-3)) & \
            (np.abs(s - path.length) > 1e-3) & (s < path.end - 1e-3)
        held = (s_dot < WAIT_SPEED_M_S) & away_from_ends & (t >= start)
        waits = true_runs(held)
        result |= {"waits": len(waits), "wait_time_s": float(held.sum() * dt),
                   "wait_starts_s": [float(t[a]) for a, _ in waits][:20]}
    if scenario.person.take_bite.enabled and series.person_pose.size:
        result["bite"] = bite_metrics(series, scenario, path, bite_samples(series, scenario)
                                      if taking is None else taking)
    return result


def bite_samples(series: TimeSeries, scenario: Scenario) -> np.ndarray:
    """(T,): the samples in which the person takes the bite (person/bite_transfer.py): from
    the first whose logged pose leaves his own motion's, for the lean's duration."""
    bite = take_bite(scenario.person)
    taking = np.zeros(series.t.size, dtype=bool)
    if bite is None or not series.person_pose.size:
        return taking
    n = len(POSE_NAMES)
    own, _, _ = person_and_motion(scenario.person)[1].sample(series.t)
    off = np.flatnonzero(np.abs(series.person_pose[:, :n] - own).max(axis=1) > 1e-9)
    if off.size:
        began = series.t[off[0]]
        taking = (series.t >= began) & (series.t <= began + bite.duration)
    return taking


def bite_metrics(series: TimeSeries, scenario: Scenario, path: ScaledPath,
                 taking: np.ndarray) -> dict:
    """When he leaned in (None if he never did), the least distance from his mouth to the
    tool point while he took the bite (the samples `taking`), and how far the tool point
    gave way before the path's return (m)."""
    if not taking.any():
        return {"taken_at_s": None}
    n = len(POSE_NAMES)
    body = seated_body(scenario.person)
    tip = series.tip_position[taking]
    mouths = np.array([body.mouth_point(pose) for pose in series.person_pose[taking, :n]])
    before_return = series.path[taking, 0] <= path.length if series.path.size else np.ones(
        tip.shape[0], dtype=bool)
    gave_way = np.linalg.norm(tip[before_return] - tip[0], axis=1)
    return {"taken_at_s": float(series.t[taking][0]),
            "lips_nearest_tool_point_m": float(np.linalg.norm(tip - mouths, axis=1).min()),
            # None: the path was on its way back when he leaned in
            "tool_gave_way_m": float(gave_way.max()) if gave_way.size else None}


def unhindered_arrival(path: ScaledPath, scenario: Scenario) -> float:
    """When the spoon arrives (within SPOON_ARRIVAL_M of its end) with nothing in the way: the
    schedule's own arrival, the slow approach's included (the path block's feedback and
    update played alone)."""
    if path.speed_cap is None:
        return path.nominal_arrival
    period = scenario.control.period
    state, t = np.array([0.0, 0.0, 1.0, path.nominal_return]), 0.0
    while state[0] < path.length - SPOON_ARRIVAL_M and t < scenario.run_duration:
        s_ddot = path.nominal_acceleration(state[0], state[1], t, state[3], period)
        state = advance(path, state, s_ddot, s_ddot, t, period)
        t += period
    return t
