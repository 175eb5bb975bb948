"""One run's folder: scenario.yaml, timeseries.npz, metrics.json, figures/, replay.html.

The run is written into a fresh folder that replaces the target whole
(output_folder.replaced), so a reused folder never mixes two runs. Inside it,
each file is written atomically as soon as what it holds is computed, in that
order, so a later step that fails (a figure, the replay) loses nothing before
it; whatever stops the run, metrics.json's status says so.
"""

from __future__ import annotations

import json
import math
import traceback
from collections.abc import Callable
from pathlib import Path

from lwa4_drake.common.atomic import write_text_atomically
from lwa4_drake.common.errors import ScenarioError, is_interrupt, one_line
from lwa4_drake.results.figures import run_figures
from lwa4_drake.results.metrics import (
    compute_metrics,
    person_approach_speeds,
    person_separation,
)
from lwa4_drake.results.output_folder import replaced
from lwa4_drake.robot.limits import joint_limits
from lwa4_drake.simulation.scenario import Scenario, scenario_yaml
from lwa4_drake.simulation.simulate import simulate
from lwa4_drake.simulation.timeseries import TimeSeries

SCENARIO_FILE = "scenario.yaml"
SERIES_FILE = "timeseries.npz"
METRICS_FILE = "metrics.json"
REPLAY_FILE = "replay.html"
ERROR_FILE = "error.txt"
FIGURES_FOLDER = "figures"
#: A run of a scenario other than `simulate`: (scenario, the run's folder) -> its series and
#: metrics of its own.
Run = Callable[[Scenario, Path], tuple[TimeSeries, dict]]


def json_safe(value):
    """Non-finite floats become None, so the file is strict JSON."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: json_safe(v) for key, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def write_json(path: Path, data: dict) -> None:
    write_text_atomically(path, json.dumps(json_safe(data), indent=2, sort_keys=True) + "\n")


def run_to_folder(
    scenario: Scenario,
    out: Path,
    replay: bool = True,
    progress: Callable[[float, float], None] | None = None,
    figures: bool = True,
    force: bool = False,
    run: Run | None = None,
) -> dict:
    """Simulate `scenario` into a new folder that replaces `out`; returns the metrics.

    `run(scenario, folder)` in place of `simulate` gives the series and metrics of its own
    (the hardware path, which also writes its files into the folder).

    A step that raises, after the simulation or before it, ends the run with status
    "failed" and Ctrl-C with "interrupted" (not raised again); what was written stays.
    `out` must be absent, empty or a run folder of ours, unless `force`.
    """
    with replaced(out, force) as folder:
        metrics = {"scenario": scenario.name}
        step = "writing the scenario"
        try:
            write_text_atomically(folder / SCENARIO_FILE, scenario_yaml(scenario))
            step = "simulating"
            series, extra = (simulate(scenario, progress=progress), {}) if run is None \
                else run(scenario, folder)
            step = "writing the series and metrics"
            series.save(folder / SERIES_FILE)
            if series.t.size == 0 and series.status != "interrupted":  # nothing to judge
                step = "simulating"
                raise RuntimeError(series.message or "the run logged no sample")
            separation = person_separation(series, scenario) if scenario.person.enabled \
                else None
            metrics = compute_metrics(series, scenario, joint_limits(scenario.arm.plant),
                                      separation) | extra
            write_json(folder / METRICS_FILE, metrics)
            if series.status != "interrupted":
                if figures:
                    step = "drawing the figures"
                    approach = person_approach_speeds(series, scenario) \
                        if scenario.person.enabled else None
                    run_figures(series, folder / FIGURES_FOLDER, separation, approach,
                                scenario.safety.activation_distance)
                if replay:
                    from lwa4_drake.results.replay import write_replay

                    step = "writing the replay"
                    write_replay(series, scenario, folder / REPLAY_FILE)
        except (Exception, KeyboardInterrupt) as error:  # noqa: BLE001 - reported as status
            metrics = metrics | _stop_status(error, step)
            write_json(folder / METRICS_FILE, metrics)
    return metrics


def write_error_folder(folder: Path, force: bool = False) -> None:
    """The traceback being handled, as error.txt: the whole of a run folder that
    replaces `folder`. A folder that is not ours is left alone (the caller says why)."""
    try:
        with replaced(folder, force) as staging:
            write_text_atomically(staging / ERROR_FILE, traceback.format_exc())
    except ScenarioError:
        pass


def _stop_status(error: BaseException, step: str) -> dict:
    """metrics.json's status and message for a run stopped by `error` while at `step`."""
    if is_interrupt(error):
        return {"status": "interrupted", "message": f"interrupted while {step}"}
    return {"status": "failed",
            "message": one_line(f"{step}: {type(error).__name__}: {error}")[:300]}


def load_series(folder: Path) -> TimeSeries:
    return TimeSeries.load(Path(folder) / SERIES_FILE)


def load_metrics(folder: Path) -> dict:
    return json.loads((Path(folder) / METRICS_FILE).read_text(encoding="utf-8"))
