"""`lwa4-sim campaign`: every method on every scene, on Dask distributed.

    OUT/campaign.json        seed, scenes, methods (a resume must match them)
    OUT/scenes/scene_NNNN.yaml   each scene, a scenario file `lwa4-sim run` takes as it is
    OUT/runs/scene_NNNN/METHOD/  scenario.yaml and metrics.json of that run
    OUT/results.csv, results.parquet, campaign.md, figures/

A `LocalCluster` (processes, one thread each, `workers` of them) runs the tasks
unless `scheduler` names an existing one. Scene generation is a task too; each
(scene, method) run depends on its scene's task. The client appends each row
to results.csv the moment its run finishes, so an interrupted or crashed
campaign keeps every finished row and `resume` runs only the missing ones.
A run that raises, or whose worker is lost more often than the scheduler
allows (distributed.scheduler.allowed-failures), is a row with status "error"
and its text; a worker that dies once has its tasks rerun by the scheduler
(the nanny restarts it).
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import logging
import signal
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from lwa4_drake.common.atomic import write_text_atomically
from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.results.run_folder import SERIES_FILE, run_to_folder, write_error_folder
from lwa4_drake.robot.arm import robot
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.studies.campaign.methods import (
    check_methods,
    default_methods,
    method_overrides,
)
from lwa4_drake.studies.campaign.person_scenes import serving_scene
from lwa4_drake.studies.campaign.scenes import FAMILIES, scene_name, write_scene
from lwa4_drake.studies.campaign.table import (
    append_row,
    failed_row,
    now_utc,
    read_rows,
    row_from_folder,
    write_parquet,
)

CONFIG_FILE = "campaign.json"
#: Seconds to wait for an existing scheduler before the campaign gives up (one line, exit 2).
SCHEDULER_TIMEOUT_S = 10
RESULTS_FILE = "results.csv"


@dataclass
class CampaignConfig:
    """What to run and where. methods: preset names (empty: every supported preset)."""

    out: Path
    scenes: int = 20
    seed: int = 0
    methods: list[str] = field(default_factory=list)
    scheduler: str | None = None
    workers: int = 2
    resume: bool = False
    family: str = "spheres"  # scenes/FAMILIES: sphere obstacles, or the moving person
    robot: str = "lwa4"  # every scene's `robot:` (a shipped robot or a NAME.robot.yaml)


def scene_task(seed: int, index: int, folder: str, family: str = "spheres",
               robot_name: str = "lwa4") -> str:
    """The scene file's path; generated unless it is already there (a resumed campaign)."""
    path = Path(folder) / f"{scene_name(index)}.yaml"
    return str(path if path.exists()
               else write_scene(seed, index, Path(folder), family, robot_name))


def method_task(scene_path: str, method: str, runs: str) -> dict:
    """Run one preset on one scene into runs/scene/method; never raises."""
    scene = Path(scene_path).stem
    folder = Path(runs) / scene / method
    start = time.perf_counter()
    try:
        scenario = load_scenario(scene_path, list(method_overrides(method)))
        metrics = run_to_folder(scenario, folder, replay=False, figures=False)
        if metrics.get("status") == "failed":  # the folder keeps what was computed
            row = failed_row(scene, method, metrics["message"])
        else:
            row = row_from_folder(scene, method, folder)
            (folder / SERIES_FILE).unlink()
    except Exception as error:  # noqa: BLE001 - a failed run is a row, never a stop
        write_error_folder(folder)
        row = failed_row(scene, method, f"{type(error).__name__}: {error}")
    row["run_time_s"] = time.perf_counter() - start
    return row


@contextlib.contextmanager
def dask_client(scheduler: str | None, workers: int) -> Iterator:
    """A client of `scheduler`, or of a LocalCluster of `workers` single-thread processes."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
        except (OSError, ValueError, TypeError) as error:
            raise ScenarioError(f"--scheduler {scheduler}: cannot connect: "
                                f"{' '.join(str(error).split())}") from None
        with client:
            yield client
        return
    with _workers_ignore_ctrl_c():
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=":0", silence_logs=logging.ERROR)
    with cluster, Client(cluster) as client:
        yield client


@contextlib.contextmanager
def _workers_ignore_ctrl_c() -> Iterator[None]:
    """Worker processes started inside inherit an ignored SIGINT: Ctrl-C reaches the whole
    process group, and only the client should act on it (cancel, close the cluster)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _check_config(config: CampaignConfig) -> dict:
    """The campaign.json contents; a folder of another seed, or finished rows without
    `resume`, are refused (one-line ScenarioError)."""
    if config.scenes < 1:
        raise ScenarioError(f"--scenes: must be >= 1, got {config.scenes}")
    if config.workers < 1:
        raise ScenarioError(f"--workers: must be >= 1, got {config.workers}")
    if config.family not in FAMILIES:
        raise ScenarioError(f"--family: must be one of {', '.join(FAMILIES)}, got "
                            f"{config.family!r}")
    try:
        robot(config.robot)
    except ValueError as error:
        raise ScenarioError(f"--robot: {error}") from None
    if config.family != "spheres":
        serving_scene(config.robot)
    check_methods(config.methods, config.family)
    path = Path(config.out) / CONFIG_FILE
    if path.exists():  # its scene files are reused: they must be of this seed and family
        before = json.loads(path.read_text(encoding="utf-8"))
        if before["seed"] != config.seed:
            raise ScenarioError(f"{path}: a campaign of seed {before['seed']}, not "
                                f"{config.seed}: choose another --out")
        if before.get("robot", "lwa4") != config.robot:
            raise ScenarioError(f"{path}: a campaign of the robot {before.get('robot', 'lwa4')}"
                                f", not {config.robot}: choose another --out")
        if before.get("family", "spheres") != config.family:
            raise ScenarioError(f"{path}: a campaign of {before.get('family', 'spheres')} "
                                f"scenes, not {config.family}: choose another --out")
    if (Path(config.out) / RESULTS_FILE).exists() and not config.resume:
        raise ScenarioError(f"{Path(config.out) / RESULTS_FILE} exists: pass --resume to "
                            "complete it, or choose another --out")
    return {"seed": config.seed, "scenes": config.scenes, "methods": config.methods,
            "family": config.family, "robot": config.robot}


def run_campaign(
    config: CampaignConfig,
    on_row: Callable[[dict, int, int], None] | None = None,
    on_note: Callable[[str], None] | None = None,
) -> list[dict[str, str]]:
    """Run the missing rows of the campaign, then write the table and the report.

    Returns every row of results.csv. On KeyboardInterrupt the pending runs are
    cancelled and the interrupt is raised again; the finished rows are kept.
    """
    if not config.methods:
        methods, skipped = default_methods(config.family)
        config = dataclasses.replace(config, methods=methods)
        if skipped and on_note is not None:
            why = next(iter(skipped.values())).split(": ", 1)[-1].split(" (known")[0]
            on_note(f"skipped the methods this Scenario does not support: "
                    f"{', '.join(skipped)} ({why})")
    out = Path(config.out)
    recorded = _check_config(config)
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomically(out / CONFIG_FILE, json.dumps(recorded, indent=2) + "\n")
    results = out / RESULTS_FILE
    done = {(row["scene"], row["method"]) for row in read_rows(results)}
    todo = [(scene_name(i), i, method) for i in range(config.scenes) for method in config.methods
            if (scene_name(i), method) not in done]
    if todo:
        _run_rows(config, todo, results, on_row)
    rows = read_rows(results)
    write_parquet(results)
    from lwa4_drake.studies.campaign.report import write_report

    write_report(rows, out, robot(config.robot).name)
    return rows


def _run_rows(config: CampaignConfig, todo: list[tuple[str, int, str]], results: Path,
              on_row: Callable[[dict, int, int], None] | None) -> None:
    from distributed import as_completed

    out = Path(config.out)
    with dask_client(config.scheduler, config.workers) as client:
        scenes = {}
        for _, index, _ in todo:
            if index not in scenes:
                scenes[index] = client.submit(scene_task, config.seed, index,
                                              str(out / "scenes"), config.family,
                                              config.robot, pure=False)
        futures = {client.submit(method_task, scenes[index], method, str(out / "runs"),
                                 pure=False): (scene, method)
                   for scene, index, method in todo}
        try:
            for finished, future in enumerate(as_completed(futures), start=1):
                scene, method = futures[future]
                try:
                    row = future.result()
                except Exception as error:  # noqa: BLE001 - a lost worker, a failed scene
                    row = failed_row(scene, method, f"{type(error).__name__}: {error}")
                row["finished_utc"] = now_utc()
                append_row(results, row)
                if on_row is not None:
                    on_row(row, finished, len(futures))
        except BaseException:
            client.cancel(list(futures) + list(scenes.values()))
            raise
