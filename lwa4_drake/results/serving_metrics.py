"""Whether the meal was served: the bite delivered to the mouth where it is, and
what the schedule gave up for it (waits, back-offs), not the path error.

A bite is delivered at the first sample, within person.bite_time_budget of the path's start,
where the spoon (the tip) is within SPOON_TOLERANCE_M of the standoff point of the mouth's
current position (person.spoon_standoff along the face's current forward direction) and the
mouth is still (slower than MOUTH_STILL_M_S). A wait is an interval in which the scaled path
stands or backs off (ṡ < WAIT_SPEED_M_S) away from its ends, after the path's start: the
schedule giving way to the person (control/path_scaling.py); the designed wait at the mouth
is not one.
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.common.runs import true_runs
from lwa4_drake.control.path_scaling import (
    ARRIVAL_TOLERANCE_M,
    SCHEDULED_S_INDEX,
    ScaledPath,
    advance,
)
from lwa4_drake.person.body import POSE_NAMES
from lwa4_drake.person.motion_source import seated_body
from lwa4_drake.simulation.diagram import scaled_path, spoon_target
from lwa4_drake.simulation.scenario import Scenario
from lwa4_drake.simulation.timeseries import TimeSeries

#: The spoon is at the mouth's standoff point within this distance (m).
SPOON_TOLERANCE_M = 2e-3
#: The mouth counts as still below this speed (m/s).
MOUTH_STILL_M_S = 0.02
#: The path stands when slower than this (m/s).
WAIT_SPEED_M_S = 1e-3
#: Samples farther than this from the neutral mouth's standoff point (m) are not looked at.
SEARCH_RADIUS_M = 0.1


def serving_metrics(series: TimeSeries, scenario: Scenario, dt: float) -> dict:
    """delivered, delivered_at_s, time_to_deliver_s (from the path's start), delivery_delay_s
    (against the unhindered schedule), the budget, and the waits (count, total time)."""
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
        zero = np.zeros(n)
        for i in near:
            pose, rate = series.person_pose[i, :n], series.person_pose[i, n:]
            mouth = body.mouth_state(pose, rate, zero)
            point = mouth[0] + standoff * body.facing(pose)
            if (np.linalg.norm(tip[i] - point) <= SPOON_TOLERANCE_M
                    and np.linalg.norm(mouth[1]) <= MOUTH_STILL_M_S):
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
    return result


def unhindered_arrival(path: ScaledPath, scenario: Scenario) -> float:
    """When the spoon reaches the mouth with nothing in the way: the schedule's own arrival,
    the slow approach's included (the path block's feedback and update played alone)."""
    if path.speed_cap is None:
        return path.nominal_arrival
    period = scenario.control.period
    state, t = np.array([0.0, 0.0, 1.0, path.nominal_return]), 0.0
    while state[0] < path.length - ARRIVAL_TOLERANCE_M and t < scenario.run_duration:
        s_ddot = path.nominal_acceleration(state[0], state[1], t, state[3], period)
        state = advance(path, state, s_ddot, s_ddot, t, period)
        t += period
    return t
