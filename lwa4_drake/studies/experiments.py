"""Section 6 as runs in parallel processes: the sweeps and the whole reproduction.

A job is a shipped scenario plus --set overrides and an output folder. Jobs run
in a process pool (spawned, so each has its own Drake); a job that fails is
recorded with its error and the others go on; each finished job's row is
written to the summary at once, so an interrupted sweep keeps what finished.
The batch folder is marked as ours; each member is a run folder of its own,
replaced whole when its job finishes (output_folder).
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

from pydrake.common.yaml import yaml_dump

from lwa4_drake.common.atomic import write_text_atomically
from lwa4_drake.common.errors import ScenarioError, one_line
from lwa4_drake.common.names import checked_name
from lwa4_drake.control.trajectory import TrapezoidalProfile
from lwa4_drake.results.output_folder import BATCH, claim, mark
from lwa4_drake.results.run_folder import run_to_folder, write_error_folder
from lwa4_drake.simulation.scenario import Scenario, load_scenario

#: Seconds simulated after the motion ends when a job fits its duration to the motion.
SETTLE_AFTER_MOTION_S = 1.0


@dataclass(frozen=True)
class Job:
    folder: str
    scenario: str
    overrides: tuple[str, ...] = ()
    fit_duration: bool = False
    replay: bool = False
    value: float | None = None
    figures: bool = True  # the run folder's own figures/ (the report draws its own)

    def __post_init__(self) -> None:
        for part in self.folder.split("/"):
            checked_name(part, f"job folder {self.folder!r}")


def yaml_number(value: float) -> str:
    """`value` as YAML text that reads back as a number (PyYAML reads 1e+20 as text)."""
    return yaml_dump(float(value)).splitlines()[0]


@dataclass(frozen=True)
class Sweep:
    """One parameter of a shipped scenario, swept over values."""

    scenario: str
    key: str
    values: tuple[float, ...]
    fit_duration: bool = False

    def jobs(self, values: Sequence[float] | None = None, replay: bool = False,
             overrides: Sequence[str] = ()) -> list[Job]:
        """One job a value; `overrides` (`key=value`) apply to every member."""
        leaf = self.key.rsplit(".", 1)[-1]
        return [
            Job(f"{leaf}_{format(value, 'g').replace('+', '')}", self.scenario,
                (f"{self.key}={yaml_number(value)}", *overrides), self.fit_duration, replay,
                float(value))
            for value in (values or self.values)
        ]


SWEEPS = {
    "escape": Sweep("escape_sweep", "avoidance.escape_velocity",
                    (0.1, 0.5, 1.0, 2.0, 5.0, 7.0, 10.0, 12.0, 15.0, 20.0)),
    "speed": Sweep("speed_sweep", "trajectory.peak_speed", (0.06, 0.24, 0.48),
                   fit_duration=True),
}

SUMMARY_COLUMNS = ("folder", "value", "status", "min_distance_m", "min_distance_link2_m",
                   "max_tracking_error_m", "max_tracking_error_after_4s_m",
                   "min_clearance_margin_m", "within_limits", "max_joint_speed_ratio",
                   "max_path_error_m", "completed", "delay_s", "wall_time_s", "error")


def job_scenario(job: Job) -> Scenario:
    scenario = load_scenario(job.scenario, list(job.overrides))
    if job.fit_duration:
        t = scenario.trajectory
        length = sum(x * x for x in t.displacement) ** 0.5
        motion = TrapezoidalProfile(length, t.peak_speed, t.acceleration, t.start_time)
        scenario.duration = t.start_time + motion.duration + SETTLE_AFTER_MOTION_S
    return scenario


def run_job(job: Job, out: str, force: bool = False) -> dict:
    """Run one job into out/job.folder; never raises (errors go into the row)."""
    row = {"folder": job.folder, "value": job.value}
    try:
        metrics = run_to_folder(job_scenario(job), Path(out) / job.folder, job.replay,
                                force=force, figures=job.figures)
    except Exception as error:  # noqa: BLE001 - a failed member is reported, not fatal
        row.update(status="error", error=one_line(f"{type(error).__name__}: {error}"))
        write_error_folder(Path(out) / job.folder, force)
        return row
    link_two = [v for k, v in metrics.get("min_distance_by_pair_m", {}).items()
                if k.startswith("link2/")]
    row.update(
        status=metrics["status"],
        min_distance_m=metrics.get("min_distance_m"),
        min_distance_link2_m=min(link_two) if link_two else None,
        max_tracking_error_m=metrics.get("max_tracking_error_m"),
        max_tracking_error_after_4s_m=metrics.get("max_tracking_error_after_4s_m"),
        **{key: metrics.get(key) for key in ("min_clearance_margin_m", "within_limits",
                                             "max_joint_speed_ratio", "max_path_error_m",
                                             "completed", "delay_s")},
        wall_time_s=metrics.get("wall_time_s"),
        error=metrics["message"],
    )
    return row


def _summary_text(rows: Sequence[dict]) -> str:
    stream = io.StringIO()
    writer = csv.DictWriter(stream, fieldnames=SUMMARY_COLUMNS, extrasaction="ignore",
                            lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({key: ("" if row.get(key) is None else row.get(key))
                         for key in SUMMARY_COLUMNS})
    return stream.getvalue()


@dataclass
class Batch:
    """The rows of a set of jobs, in job order, as far as they have finished."""

    jobs: list[Job]
    rows: dict[str, dict] = field(default_factory=dict)

    def ordered_rows(self) -> list[dict]:
        return [self.rows[job.folder] for job in self.jobs if job.folder in self.rows]


def run_jobs(
    jobs: Sequence[Job],
    out: Path,
    workers: int | None = None,
    summary: Path | None = None,
    on_done: Callable[[dict, int, int], None] | None = None,
    force: bool = False,
) -> Batch:
    """Run `jobs` in `workers` processes (default: all cores); rows in job order.

    `out` must be absent, empty or a batch folder of ours, unless `force`. With
    `summary`, the CSV is rewritten atomically after every finished job. On
    KeyboardInterrupt the pending jobs are cancelled, the summary keeps the
    finished ones, and the interrupt is raised again.
    """
    batch = Batch(list(jobs))
    folders = [job.folder for job in batch.jobs]
    if len(set(folders)) != len(folders):
        twice = sorted({f for f in folders if folders.count(f) > 1})
        raise ScenarioError(f"two jobs would share a folder: {', '.join(twice)}")
    out = claim(out, BATCH, force)
    mark(out, BATCH)
    workers = max(1, min(workers or os.cpu_count() or 1, len(batch.jobs) or 1))
    executor = ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"))
    try:
        pending = {executor.submit(run_job, job, str(out), force): job for job in batch.jobs}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                job = pending.pop(future)
                try:
                    row = future.result()
                except Exception as error:  # noqa: BLE001 - a crashed worker process
                    row = {"folder": job.folder, "value": job.value, "status": "error",
                           "error": f"worker failed: {error}"}
                batch.rows[job.folder] = row
                if summary is not None:
                    write_text_atomically(summary, _summary_text(batch.ordered_rows()))
                if on_done is not None:
                    on_done(row, len(batch.rows), len(batch.jobs))
    except KeyboardInterrupt:
        executor.shutdown(wait=False, cancel_futures=True)
        raise
    executor.shutdown(wait=True)
    return batch


def run_sweep(name: str, out: Path, values: Sequence[float] | None = None,
              workers: int | None = None, replay: bool = False,
              on_done: Callable[[dict, int, int], None] | None = None,
              force: bool = False, overrides: Sequence[str] = ()) -> Batch:
    """`lwa4-sim sweep`: members, summary.csv and the sweep figure (Fig. 16 or 17);
    `overrides` apply to every member."""
    from lwa4_drake.results.figures import escape_sweep, speed_sweep
    from lwa4_drake.results.run_folder import load_series

    sweep = SWEEPS[name]
    load_scenario(sweep.scenario, list(overrides))  # a bad override: one error, not N members
    out = Path(out)
    batch = run_jobs(sweep.jobs(values, replay, overrides), out, workers, out / "summary.csv",
                     on_done, force)
    members = [(row["value"], load_series(out / row["folder"])) for row in batch.ordered_rows()
               if row["status"] != "error"]
    draw = escape_sweep if name == "escape" else speed_sweep
    draw(members, out / f"{name}_sweep.png")
    return batch
