"""The results table: one row per (scene, method), made from that run's folder.

A row is a pure function of the run folder (metrics.json, scenario.yaml,
timeseries.npz), so a campaign row is what `lwa4-sim run scene.yaml --set ...`
measures. results.csv is appended one whole line per finished row (a single
write, flushed and synced); a line cut short by a crash is dropped when the
table is read back, and the file is rewritten without it.
"""

from __future__ import annotations

import csv
import io
import math
import os
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from lwa4_drake.common.atomic import write_text_atomically
from lwa4_drake.person.contact_monitor import AVOIDABLE, INTENDED, ROBOT_CAUSED, UNAVOIDABLE
from lwa4_drake.results.run_folder import SCENARIO_FILE, load_metrics, load_series
from lwa4_drake.simulation.scenario import Scenario, load_scenario
from lwa4_drake.studies.path_feasibility import path_feasibility, path_passage

#: The contact causes' columns (contacts_<short>).
CAUSE_COLUMNS = {ROBOT_CAUSED: "robot_caused", AVOIDABLE: "avoidable",
                 UNAVOIDABLE: "unavoidable", INTENDED: "intended"}
#: Success: no penetration and the task error below this (m).
TASK_ERROR_SUCCESS_M = 1e-3
#: Success within limits: clearance >= d_s − this (m), within the URDF's limits
#: (results/limit_metrics.py), the tip within TASK_ERROR_SUCCESS_M of the path curve, and
#: arrived before the run ends.
CLEARANCE_TOLERANCE_M = 1e-3
#: Statuses of a run that did not finish its duration, or raised.
FAILED_STATUSES = ("error", "failed", "diverged")
#: With a person: the bite (results/serving_metrics.py) and the contacts by cause
#: (person/contact_monitor.py), each contact as "time pair (region, cause): v_rel, force /
#: limit" in `contacts`.
MEAL_COLUMNS = ("bite_delivered", "delivery_delay_s", "waits", "robot_approach_violations",
                "clearance_rule_violations", "samples_within_activation",
                *(f"contacts_{short}" for short in CAUSE_COLUMNS.values()), "contacts")
#: Columns that measure the machine, not the method: left out when runs are compared.
TIMING_COLUMNS = ("tick_cost_us", "wall_time_s", "run_time_s", "finished_utc")
COLUMNS = (
    "scene", "method", "obstacles", "status", "success", "success_within_limits", "collided",
    "frozen", "min_capsule_distance_m", "max_task_error_m", "after_motion_task_error_m",
    "velocity_violation_s", "velocity_violation_max_rad_s", "effort_violation_s",
    "effort_violation_max_nm", "position_violation_s", "position_violation_max_rad",
    "max_joint_speed_rad_s", "max_abs_torque_nm", "within_limits", "max_joint_speed_ratio",
    "min_position_limit_margin_rad", "min_clearance_margin_m", "max_path_error_m", "completed",
    "delay_s", "time_scaling_active_s", "max_back_off_m", "path_blocked", "path_passage",
    "path_graph", *MEAL_COLUMNS, "tick_cost_us", "wall_time_s", "run_time_s", "error",
    "finished_utc",
)


def _violation(report: dict) -> tuple[float, float | None]:
    """(longest time one joint spent beyond its limit, largest excess) of one kind."""
    if not report:
        return 0.0, None
    return (max(v["duration_s"] for v in report.values()),
            max(v["max_excess"] for v in report.values()))


def row_from_folder(scene: str, method: str, folder: Path) -> dict:
    """The table row of one finished run folder."""
    folder = Path(folder)
    metrics = load_metrics(folder)
    scenario = load_scenario(str(folder / SCENARIO_FILE))
    series = load_series(folder)
    moving = np.flatnonzero(np.linalg.norm(np.diff(series.x_desired, axis=0), axis=1) > 0)
    motion_end = series.t[moving[-1] + 1] if moving.size else scenario.trajectory.start_time
    error = np.linalg.norm(series.task_error, axis=1)
    after = series.t >= motion_end
    limits = metrics["joint_limit_violations"]
    velocity, effort, position = (_violation(limits[k]) for k in ("velocity", "effort", "position"))
    distance = metrics["min_capsule_distance_m"]
    steps = metrics["sim_time_s"] / scenario.control.period
    success = (metrics["status"] == "ok" and distance is not None and distance >= 0
               and metrics["max_tracking_error_m"] is not None
               and metrics["max_tracking_error_m"] < TASK_ERROR_SUCCESS_M)
    return {
        "scene": scene, "method": method, "obstacles": len(scenario.obstacles),
        "status": metrics["status"], "success": success,
        "success_within_limits": success_within_limits(metrics),
        "collided": metrics["collided"], "frozen": metrics["status"] == "frozen",
        "min_capsule_distance_m": distance,
        "max_task_error_m": metrics["max_tracking_error_m"],
        "after_motion_task_error_m": float(error[after].max()) if after.any() else None,
        "velocity_violation_s": velocity[0], "velocity_violation_max_rad_s": velocity[1],
        "effort_violation_s": effort[0], "effort_violation_max_nm": effort[1],
        "position_violation_s": position[0], "position_violation_max_rad": position[1],
        "max_joint_speed_rad_s": metrics["max_joint_speed_rad_s"],
        "max_abs_torque_nm": metrics["max_abs_torque_nm"],
        **{key: metrics.get(key) for key in (
            "within_limits", "max_joint_speed_ratio", "min_position_limit_margin_rad",
            "min_clearance_margin_m", "max_path_error_m", "completed", "delay_s",
            "time_scaling_active_s", "max_back_off_m")},
        "path_blocked": path_blocked(scenario, metrics),
        **path_graph_cells(scenario, metrics),
        **meal_cells(metrics.get("person")),
        "tick_cost_us": 1e6 * metrics["wall_time_s"] / steps if steps else None,
        "wall_time_s": metrics["wall_time_s"],
        "error": metrics["message"],
    }


def meal_cells(person: dict | None) -> dict:
    """The MEAL_COLUMNS of a run with a person (empty cells without)."""
    if person is None or "serving" not in person:
        return dict.fromkeys(MEAL_COLUMNS)
    serving, monitor = person["serving"], person["contact_monitor"]
    return {
        "bite_delivered": serving["delivered"], "delivery_delay_s": serving["delivery_delay_s"],
        "waits": serving.get("waits"),
        "robot_approach_violations": monitor["robot_approach_violations"],
        "clearance_rule_violations": monitor.get("clearance_rule_violations"),
        "samples_within_activation": monitor.get("samples_within_activation"),
        **{f"contacts_{short}": monitor["contacts_by_cause"].get(cause, 0)
           for cause, short in CAUSE_COLUMNS.items()},
        "contacts": "; ".join(
            f"{c['time_s']:.2f} s {c['pair']} ({c['region']}, {c['cause']}): "
            f"{c['relative_speed_m_s']:.2f} m/s, {c['estimated_force_n']:.0f} N / "
            + (f"{c['force_limit_n']:.0f} N" if c["force_limit_n"] is not None
               else "no contact permitted") for c in monitor["contact_list"]),
    }


def _stopped_short_among_spheres(scenario: Scenario, metrics: dict) -> bool:
    """A scaled path among spheres that stopped short within its clearance (a moving person
    is no static scene)."""
    return bool(scenario.trajectory.time_scaling and not metrics.get("completed")
                and metrics["status"] == "ok" and not scenario.person.enabled)


def path_blocked(scenario: Scenario, metrics: dict) -> bool | None:
    """For a run that stopped short among spheres: whether a static IK check finds no
    posture along the path that keeps d_s (studies/path_feasibility.py); None for every
    other run (not checked)."""
    return path_feasibility(scenario).blocked \
        if _stopped_short_among_spheres(scenario, metrics) else None


def path_graph_cells(scenario: Scenario, metrics: dict) -> dict:
    """For a run that stopped short among spheres: whether the posture graph finds a chain
    of checked postures and edges to the path's end (simulation/posture_graph.py), and what
    it tried; empty cells for every other run (not checked)."""
    if not _stopped_short_among_spheres(scenario, metrics):
        return {"path_passage": None, "path_graph": None}
    found = path_passage(scenario)
    return {"path_passage": found.passage, "path_graph": found.summary()}


def success_within_limits(metrics: dict) -> bool:
    """The run kept its clearance to 1 mm, stayed within the URDF's limits, stayed within
    1 mm of the path and arrived."""
    margin, path_error = metrics.get("min_clearance_margin_m"), metrics.get("max_path_error_m")
    return bool(metrics["status"] == "ok" and metrics.get("within_limits")
                and margin is not None and margin >= -CLEARANCE_TOLERANCE_M
                and path_error is not None and path_error < TASK_ERROR_SUCCESS_M
                and metrics.get("completed"))


def failed_row(scene: str, method: str, error: str) -> dict:
    """The row of a run that raised or whose worker was lost."""
    return {"scene": scene, "method": method, "status": "error", "success": False,
            "success_within_limits": False, "error": " ".join(error.split())[:500]}


def now_utc() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="microseconds")


def _cell(value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def format_line(row: dict) -> str:
    """One CSV line (with its newline) of `row` in COLUMNS order."""
    stream = io.StringIO()
    csv.writer(stream, lineterminator="\n").writerow([_cell(row.get(key)) for key in COLUMNS])
    return stream.getvalue()


def append_row(path: Path, row: dict) -> None:
    """Append one row (the header first if the file is new) as a single synced write."""
    path = Path(path)
    text = format_line(row)
    if not path.exists() or path.stat().st_size == 0:
        text = ",".join(COLUMNS) + "\n" + text
    elif _header(path) != list(COLUMNS):  # written by a version with other columns
        rows = read_rows(path)
        write_text_atomically(path, ",".join(COLUMNS) + "\n"
                              + "".join(format_line(r) for r in rows))
    with open(path, "a", encoding="utf-8") as stream:
        stream.write(text)
        stream.flush()
        os.fsync(stream.fileno())


def _header(path: Path) -> list[str]:
    with open(path, encoding="utf-8", newline="") as stream:
        return next(csv.reader(stream), [])


def read_rows(path: Path) -> list[dict[str, str]]:
    """The complete rows of results.csv (last one kept per scene and method).

    A trailing line without its newline (a crash mid-write) is dropped from the
    file as well, so the next append starts on a line of its own.
    """
    path = Path(path)
    if not path.exists():
        return []
    text = path.read_text(encoding="utf-8")
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
        path.write_text(text, encoding="utf-8")
    rows = {}
    for row in csv.DictReader(io.StringIO(text)):
        if None in row.values():  # a row with too few cells
            continue
        rows[(row["scene"], row["method"])] = row
    return list(rows.values())


#: Parquet column types other than float64 (typed, so an all-empty column keeps its type).
_ARROW_TYPES = {
    **{key: "string" for key in ("scene", "method", "status", "error", "finished_utc",
                                 "contacts", "path_graph")},
    **{key: "bool" for key in ("success", "success_within_limits", "collided", "frozen",
                               "within_limits", "completed", "path_blocked",
                               "path_passage", "bite_delivered")},
    "obstacles": "int64",
}


def write_parquet(csv_path: Path) -> Path | None:
    """results.parquet beside results.csv, if pyarrow is installed (None otherwise)."""
    try:
        import pyarrow.csv
        import pyarrow.parquet
    except ImportError:
        return None
    from lwa4_drake.common.atomic import write_atomically

    table = pyarrow.csv.read_csv(csv_path, convert_options=pyarrow.csv.ConvertOptions(
        column_types={key: _ARROW_TYPES.get(key, "float64") for key in COLUMNS},
        strings_can_be_null=False))
    path = Path(csv_path).with_suffix(".parquet")
    write_atomically(path, lambda tmp: pyarrow.parquet.write_table(table, tmp))
    return path
