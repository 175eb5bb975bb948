"""Fuzzing at depth (strategies in tests/strategies.py).

Valid scenarios, short but with every key drawn in range, end with a documented status,
finite numbers in every logged array, and a strict-JSON metrics.json. Invalid files,
each a shipped file mutated once, exit 2 with exactly one line naming the problem.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lwa4_drake.cli import main
from lwa4_drake.results.figures import RUN_FIGURES
from lwa4_drake.results.metrics import compute_metrics
from lwa4_drake.results.run_folder import load_metrics, run_to_folder, write_json
from lwa4_drake.robot.lwa4 import default_joint_limits
from lwa4_drake.simulation.scenario import scenario_from_document
from lwa4_drake.simulation.simulate import simulate
from lwa4_drake.simulation.timeseries import TimeSeries
from tests.strategies import (
    SHIPPED,
    flow_yaml,
    invalid_scenario_files,
    scenario_documents,
)

VALID_EXAMPLES = 200
INVALID_EXAMPLES = 300
#: The statuses a valid scenario may end with (docs/guide/troubleshooting.md).
DOCUMENTED = {"ok", "collided", "diverged"}
LIMITS = default_joint_limits()
slow = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


def strict_json(text: str) -> dict:
    def refuse(constant: str):
        raise ValueError(f"not strict JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


def assert_finite(series: TimeSeries) -> None:
    """No NaN and no infinity anywhere."""
    arrays = {name: value for name, value in vars(series).items()
              if isinstance(value, np.ndarray) and value.dtype.kind == "f"}
    assert {"t", "q", "torque", "g", "distances", "directions", "safety"} <= set(arrays)
    for name, value in arrays.items():
        assert np.isfinite(value).all(), name


def starts_inside_link_one(document: dict) -> bool:
    links = document["avoidance"].get("links", [1, 2, 3, 4])
    return 1 in links and any(abs(o["position"][0]) <= 0.02 and abs(o["position"][1]) <= 0.02
                              and 0.05 <= o["position"][2] <= 0.3 for o in document["obstacles"])


@settings(slow, max_examples=VALID_EXAMPLES)
@given(scenario_documents())
def test_valid_scenarios_end_with_a_documented_status(document):
    scenario = scenario_from_document(document, "fuzz")
    series = simulate(scenario)
    metrics = compute_metrics(series, scenario, LIMITS)
    assert metrics["status"] in DOCUMENTED, metrics["message"]
    assert_finite(series)
    assert series.t[-1] <= scenario.duration + 1e-9
    if starts_inside_link_one(document):
        assert metrics["initial_penetration"] and metrics["collided"]
    with tempfile.TemporaryDirectory() as folder:
        write_json(Path(folder) / "metrics.json", metrics)
        assert strict_json((Path(folder) / "metrics.json").read_text())["status"] == \
            metrics["status"]


@settings(slow, max_examples=8)
@given(scenario_documents())
def test_valid_scenarios_write_a_whole_run_folder(document):
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "o"
        metrics = run_to_folder(scenario_from_document(document, "fuzz"), out, replay=False)
        assert metrics["status"] in DOCUMENTED, metrics["message"]
        assert load_metrics(out) == strict_json((out / "metrics.json").read_text())
        assert set(RUN_FIGURES) <= {path.name for path in (out / "figures").iterdir()}


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_the_unmutated_files_are_valid(name):
    """So that each mutation below is what makes its file invalid."""
    scenario_from_document(json.loads(json.dumps(SHIPPED[name])), name)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"{name}.yaml"
        path.write_text(flow_yaml(SHIPPED[name]))
        assert main(["validate", str(path)]) == 0


@settings(slow, max_examples=INVALID_EXAMPLES,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(mutant=invalid_scenario_files(), command=st.sampled_from(["validate", "run"]))
def test_invalid_scenario_files_exit_2_with_one_line(mutant, command, tmp_path_factory, capsys):
    text, expected = mutant
    folder = Path(tempfile.mkdtemp(dir=tmp_path_factory.getbasetemp()))
    path = folder / "mutant.yaml"
    path.write_text(text)
    arguments = [command, str(path)] + (["--out", str(folder / "out")] if command == "run" else [])
    assert main(arguments) == 2
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"lwa4-sim: error: {path}: ") and expected in lines[0], lines[0]
    assert captured.out == "" and not (folder / "out").exists()
