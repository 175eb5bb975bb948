"""The bench's machinery, on tiny sizes (speed itself is measured by `lwa4-sim bench`)."""

from __future__ import annotations

import numpy as np
import pytest

from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.simulation.simulate import simulate
from lwa4_drake.studies.bench import (
    LIMITS_FILTER,
    LIMITS_FILTER_STIFF,
    format_bench,
    reference_run,
    safety_filter_cost,
    scaling,
    scenes_speed,
    tick_cost,
)


def test_cpp_reference_tracks_the_trajectory_our_run_produced():
    scenario = load_scenario("benchmark", ["duration=1.0"])
    series = simulate(scenario)
    q_reference = reference_run(scenario, series)()
    count = min(len(q_reference), len(series.q))
    assert count > 900
    assert np.abs(q_reference[:count] - series.q[:count]).max() < 0.02  # rad


def test_tick_parts_and_scaling_report_every_field():
    scenario = load_scenario("benchmark", ["duration=0.2", "control.runtime=blocks"])
    series = simulate(scenario)
    states = np.hstack([series.q, series.qdot])[::20]
    times = series.t[::20]
    cost = tick_cost(scenario, states, times)
    assert set(cost) == {"tick", "compiled_dynamics", "drake_distance_query", "compiled_arithmetic",
                         "dispatch_and_glue"}
    assert all(0 < v["median_us"] <= v["p99_us"] for k, v in cost.items()
               if k != "dispatch_and_glue")
    result = scaling("benchmark", states[:3], times[:3], rounds=1)
    assert [r["pairs"] for r in result["rows"]] == [4, 8, 16, 32, 64, 128]
    def runtime(wall: float, tick: float, serving: float) -> dict:
        return {"benchmark": {"sim_time_s": 6.0, "control_period_s": 0.001, "repeats": 5,
                              "wall_time_s": wall, "real_time_factor": 6.0 / wall,
                              "reference_wall_time_s": 0.5, "ratio_to_cpp_idc": wall / 0.5},
                "tick": {"median_us": tick, "p99_us": 2 * tick},
                "serving": {"scenario": "serve_raise_hand", "sim_time_s": 22.0,
                            "real_time_factor": serving},
                "serving_perceived": {"real_time_factor": serving / 2},
                "second_arm": {"real_time_factor": 9.5}}

    report = format_bench({
        "machine": {"cpu": "AMD EPYC", "cpu_count": 2},
        "runtimes": {"blocks": runtime(4.0, 36.0, 4.5), "compiled": runtime(0.75, 21.5, 8.25)},
        "tick": cost, "scaling": result,
        "sweep": {"wall_time_by_jobs_s": {"1": 20.0, "2": 10.0}, "speedup": 2.0},
        "planning": {"method": "plan+safety+limits", "scenes": 10, "complete": 9,
                     "median_s": 2.5, "worst_s": 7.25, "run_tick_us": 900.0}})
    assert "machine: AMD EPYC, 2 cores" in report and "speed-up 2.00" in report
    rows = {line.split()[0]: line.split()[1:] for line in report.splitlines()
            if line.startswith(("  blocks", "  compiled"))}
    assert rows["blocks"] == ["4.000s", "0.500s", "8.00", "36.0", "72.0", "4.50", "2.25", "9.50"]
    assert rows["compiled"][2:6] == ["1.50", "21.5", "43.0", "8.25"]
    assert "9 complete): median 2.50 s, worst 7.25 s a scene; the run's tick 900 µs" in report


@pytest.mark.parametrize("overrides", [(), LIMITS_FILTER, LIMITS_FILTER_STIFF])
def test_safety_filter_cost_reports_each_row_count(overrides):
    series = simulate(load_scenario("benchmark", ["duration=0.05"]))
    cost = safety_filter_cost(
        np.hstack([series.q, series.qdot]), active_rows=(1, 4), samples=5, overrides=overrides)
    assert set(cost) == {"1", "4"} and all(0 < v["median_us"] <= v["p99_us"]
                                            for v in cost.values())


def test_the_second_arm_row_runs_the_gen3_and_names_it():
    """`lwa4-sim bench`'s second-arm row: the Gen3's benchmark (its 4 links, one sphere), a
    real-time factor that is its simulated time over its wall time."""
    row = scenes_speed({"second_arm": ("gen3_benchmark", ())}, repeats=1)["second_arm"]
    assert row["robot"] == "kinova_gen3" and row["pairs"] == 4
    assert row["real_time_factor"] == pytest.approx(row["sim_time_s"] / row["wall_time_s"])
