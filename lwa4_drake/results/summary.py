"""The one line `lwa4-sim run` prints for a run: what matters for its kind of scene.

A serving scene is judged as a meal (results/serving_metrics.py, person/contact_monitor.py):
the bite (delivered, and when), the least margin d − d_s, whether the arm stayed within the
URDF's limits, and the contacts by cause. It does not report the task error: the spoon may
leave its path to give way to the person. Any other scene reports its tracking error and
its least distance, the paper's measures.
"""

from __future__ import annotations

from lwa4_drake.person.contact_monitor import AVOIDABLE, INTENDED, ROBOT_CAUSED, UNAVOIDABLE
from lwa4_drake.results.metrics import format_mm


def run_summary(name: str, metrics: dict) -> str:
    """`name: status; ...` for the run's metrics.json dictionary."""
    serving = metrics.get("person", {}).get("serving")
    if serving is None:
        return (f"{name}: {metrics['status']}; max tracking error "
                f"{format_mm(metrics.get('max_tracking_error_m'), 3)}, min distance "
                f"{format_mm(metrics.get('min_distance_m'), 3)}")
    if serving["delivered"]:
        bite = (f"bite delivered at {serving['delivered_at_s']:.2f} s "
                f"({serving['delivery_delay_s']:.2f} s late)")
    else:
        bite = f"no bite within {serving['bite_time_budget_s']:g} s"
    margin = metrics.get("min_clearance_margin_m")
    least = "n/a" if margin is None else f"{1e3 * margin:+.1f} mm"
    limits = (f"within limits (fastest joint at {metrics['max_joint_speed_ratio']:.2f} of its "
              f"speed)" if metrics.get("within_limits") else "NOT within the URDF's limits")
    monitor = metrics["person"].get("contact_monitor", {})
    causes = monitor.get("contacts_by_cause", {})
    contacts = " / ".join(f"{causes.get(cause, 0)} {label}" for cause, label in (
        (ROBOT_CAUSED, "robot-caused"), (AVOIDABLE, "avoidable"), (UNAVOIDABLE, "unavoidable"),
        (INTENDED, "intended")))
    return (f"{name}: {metrics['status']}; {bite}; least margin {least}; {limits}; contacts "
            f"{contacts}; robot approach violations "
            f"{monitor.get('robot_approach_violations', 0)}")
