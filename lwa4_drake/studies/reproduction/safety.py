"""The reproduction's "safety" section: the paper's method alone and with the safety filter.

For every run of the escape sweep (both distance models) and both drawback_perpendicular
cases, the report shows side by side the least exact capsule distance and the task
error, without and with the filter (d_s = safety.clearance, default 10 mm), and what
the filter did: how long it acted, how long the task yielded and by how much.
"""

from __future__ import annotations

from lwa4_drake.results.metrics import format_mm
from lwa4_drake.studies.experiments import Job

#: Reproduction folders compared with and without the filter.
COMPARED_PREFIXES = ("sweep_escape/", "sweep_escape_line/", "drawback_perpendicular/")
FILTERED_PREFIX = "safety/"
FILTER_ON = "safety.enabled=true"


def safety_jobs(jobs: list[Job]) -> list[Job]:
    """The filtered twin of each compared job (same scenario and overrides, filter on)."""
    return [Job(FILTERED_PREFIX + job.folder, job.scenario, job.overrides + (FILTER_ON,),
                job.fit_duration, False, job.value) for job in jobs
            if job.folder.startswith(COMPARED_PREFIXES)]


def safety_section(jobs: list[Job], metrics_of, clearance_m: float) -> list[str]:
    """Markdown lines; `metrics_of(folder)` gives a run's metrics.json or None (failed)."""
    lines = [
        "## Safety filter: the paper's method alone and with the filter", "",
        f"Clearance d_s = {format_mm(clearance_m, 0)}: the filter's acceptance is no link closer "
        f"than d_s − 1 mm. Distances are exact capsule distances; task errors |x_d − x|.", "",
        "| run | min distance, alone | with the filter | max task error, alone | with the filter "
        "| filter active | task yielded (max error from then) |",
        "|---|---|---|---|---|---|---|",
    ]
    for folder in (job.folder[len(FILTERED_PREFIX):] for job in jobs
                   if job.folder.startswith(FILTERED_PREFIX)):
        label = folder.replace("sweep_escape_line/", "escape sweep, line model: ").replace(
            "sweep_escape/", "escape sweep, capsules: ").replace("_", " ")
        alone, filtered = metrics_of(folder), metrics_of(FILTERED_PREFIX + folder)
        if alone is None or filtered is None:
            lines.append(f"| {label} | run failed | | | | | |")
            continue
        yielded = (f"{filtered['safety_task_yield_s']:.2f} s "
                   f"({format_mm(filtered['max_task_deviation_from_nominal_m'], 1)})"
                   if filtered["safety_task_yield_s"] > 0 else "no")
        lines.append(
            f"| {label} | {format_mm(alone['min_capsule_distance_m'])} | "
            f"{format_mm(filtered['min_capsule_distance_m'])} | "
            f"{format_mm(alone['max_tracking_error_m'], 3)} | "
            f"{format_mm(filtered['max_tracking_error_m'], 3)} | "
            f"{filtered['safety_active_s']:.2f} s | {yielded} |")
    return lines + [""]
