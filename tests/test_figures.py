"""A run's figures draw without a warning, the person's 48 pairs' legend included."""

from __future__ import annotations

import warnings

import pytest

from lwa4_drake.results.figures import LEGEND_ROWS, distances, run_figures
from lwa4_drake.results.run_folder import load_series, run_to_folder
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.simulation.simulate import simulate


@pytest.fixture(scope="module")
def served():
    return simulate(load_scenario("serve_lean", ["duration=0.1", "trajectory.allowed_delay=0"]))


def test_the_distances_of_a_served_person_draw_without_a_warning(served, tmp_path):
    assert len(served.pair_keys) > LEGEND_ROWS  # the legend takes columns
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert distances(served, tmp_path / "distances.png").stat().st_size > 0
        drawn = run_figures(served, tmp_path)
    assert {path.name for path in drawn} >= {"distances.png", "safety_filter.png",
                                             "path_progress.png"}


@pytest.mark.parametrize("name", ["serve_lean", "benchmark"])
def test_a_run_folder_is_written_without_a_warning(name, tmp_path):
    scenario = load_scenario(name, ["duration=0.1", "trajectory.allowed_delay=0"])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        metrics = run_to_folder(scenario, tmp_path / "run", replay=False)
    assert metrics["status"] == "ok", metrics["message"]
    assert [str(w.message) for w in caught] == []
    assert load_series(tmp_path / "run").t.size
