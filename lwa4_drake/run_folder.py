"""One run's folder: scenario.yaml, timeseries.npz, metrics.json, figures/, replay.html.

Each file is written atomically as soon as what it holds is computed, in that
order, so a later step that fails (a figure, the replay) loses nothing before
it; a run that diverges still writes its series and metrics.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

from lwa4_drake.atomic import write_text_atomically
from lwa4_drake.figures import run_figures
from lwa4_drake.metrics import compute_metrics
from lwa4_drake.robot import default_joint_limits
from lwa4_drake.scenario import Scenario, scenario_yaml
from lwa4_drake.simulate import TimeSeries, simulate

SCENARIO_FILE = "scenario.yaml"
SERIES_FILE = "timeseries.npz"
METRICS_FILE = "metrics.json"
REPLAY_FILE = "replay.html"
FIGURES_FOLDER = "figures"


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
) -> dict:
    """Simulate `scenario` and write its folder; returns the metrics."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomically(out / SCENARIO_FILE, scenario_yaml(scenario))
    series = simulate(scenario, progress=progress)
    series.save(out / SERIES_FILE)
    metrics = compute_metrics(series, scenario, default_joint_limits())
    write_json(out / METRICS_FILE, metrics)
    if series.status == "interrupted":
        return metrics
    if figures:
        run_figures(series, out / FIGURES_FOLDER)
    if replay:
        from lwa4_drake.replay import write_replay

        write_replay(series, scenario, out / REPLAY_FILE)
    return metrics


def load_series(folder: Path) -> TimeSeries:
    return TimeSeries.load(Path(folder) / SERIES_FILE)


def load_metrics(folder: Path) -> dict:
    return json.loads((Path(folder) / METRICS_FILE).read_text(encoding="utf-8"))
