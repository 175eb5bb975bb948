"""Campaigns: scene generation, method presets, the Dask execution, the DiffIK peer."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load

from lwa4_drake.cli import main
from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.simulation.scenario import (
    load_scenario,
    scenario_from_document,
    shipped_scenarios,
)
from lwa4_drake.simulation.simulate import simulate
from lwa4_drake.studies.campaign.execute import CampaignConfig, run_campaign
from lwa4_drake.studies.campaign.methods import (
    FAMILY_METHODS,
    METHODS,
    check_methods,
    default_methods,
)
from lwa4_drake.studies.campaign.report import failure_kinds, meal_section
from lwa4_drake.studies.campaign.scenes import GAP_M, START_CLEARANCE, scene_document
from lwa4_drake.studies.campaign.table import (
    COLUMNS,
    TIMING_COLUMNS,
    append_row,
    format_line,
    meal_cells,
    path_blocked,
    read_rows,
    row_from_folder,
)


@pytest.mark.parametrize("name", sorted(shipped_scenarios()))
def test_shipped_scenarios_name_their_law_so_the_new_defaults_change_nothing(name):
    document = yaml_load(filename=str(shipped_scenarios()[name]), private=True)
    control = document.get("control", {})
    assert {"null_space", "nonlinear_terms"} <= set(control), name
    scenario = load_scenario(name)
    assert (scenario.control.null_space, scenario.control.nonlinear_terms) == (
        control["null_space"], control["nonlinear_terms"])


def test_a_scenario_that_leaves_the_law_unset_gets_strict_and_full_n():
    control = scenario_from_document({}, "empty").control
    assert (control.null_space, control.nonlinear_terms) == ("strict", "full")


SPHERE_ON_THE_PATH = "obstacles=[{name: ob, position: [0.0, -0.06, 0.6], radius: 0.05}]"


def peer_run(*overrides: str):
    return simulate(load_scenario("benchmark", ["controller=drake_diffik", "duration=2.0",
                                                SPHERE_ON_THE_PATH, *overrides]))


def test_drake_diffik_tracks_the_task_and_keeps_its_safety_distance(capfd):
    series = peer_run("diffik.joint_velocity_limits=false")
    assert capfd.readouterr().out == ""  # OSQP's prints kept off stdout
    assert series.status == "ok", series.message
    tracked = np.linalg.norm(series.x_desired - series.tip_position, axis=1)
    assert tracked.max() < 2e-3
    # The sphere lies across link two's path (without avoidance the link runs 30 mm into
    # it): the constraint is active and holds the clearance to about 1 mm.
    assert 0.009 <= series.capsule_distances.min() < 0.0105
    assert series.capsule_distances[0].min() > 0.04


def test_drake_diffik_frozen_by_an_infeasible_qp_is_reported():
    series = peer_run("duration=0.5", "diffik.safety_distance=0.06",
                      "diffik.influence_distance=0.1")
    assert series.status == "frozen"
    assert "QP infeasible" in series.message
    assert abs(series.q - series.q[0]).max() < 1e-3


SEED = 3
SCENES = 4
QUICK_METHODS = ["none", "drake_diffik"]


def _comparable(row: dict) -> dict:
    return {key: row[key] for key in COLUMNS if key not in TIMING_COLUMNS}


def _metrics(folder: Path) -> dict:
    metrics = json.loads((folder / "metrics.json").read_text())
    metrics.pop("wall_time_s")
    return metrics


@pytest.fixture(scope="module")
def cluster():
    """A 2-worker LocalCluster shared by the tests (each start costs seconds)."""
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster, Client(cluster) as client:
        yield cluster, client


@pytest.fixture(scope="module")
def campaign(tmp_path_factory, cluster) -> Path:
    """A 4-scene campaign of two methods on the 2-worker LocalCluster."""
    out = tmp_path_factory.mktemp("campaign")
    run_campaign(CampaignConfig(out, SCENES, SEED, list(QUICK_METHODS),
                                scheduler=cluster[0].scheduler_address))
    return out


def test_campaign_rows_equal_runs_made_one_at_a_time_with_lwa4_sim_run(campaign, tmp_path):
    rows = read_rows(campaign / "results.csv")
    assert sorted((r["scene"], r["method"]) for r in rows) == sorted(
        (f"scene_{i:04d}", m) for i in range(SCENES) for m in QUICK_METHODS)
    for row in rows:
        scene = campaign / "scenes" / f"{row['scene']}.yaml"
        alone = tmp_path / row["scene"] / row["method"]
        sets = [arg for override in METHODS[row["method"]] for arg in ("--set", override)]
        assert main(["run", str(scene), *sets, "--out", str(alone), "--no-replay"]) in (0, 1)
        assert _metrics(alone) == _metrics(campaign / "runs" / row["scene"] / row["method"])
        expected = row_from_folder(row["scene"], row["method"], alone)
        assert format_line(_comparable(expected)) == format_line(_comparable(row))
    assert (campaign / "results.parquet").exists()
    report = (campaign / "campaign.md").read_text()
    assert "| `none` | 4 |" in report and "| `drake_diffik` | 4 |" in report
    assert "- To touch an obstacle in the fewest runs" in report
    assert all((campaign / "figures" / name).stat().st_size > 0 for name in (
        "min_distance_cdf.png", "success_vs_obstacles.png", "error_vs_distance.png"))


def test_scenes_are_reproducible_from_the_seed_and_validate(campaign):
    path = campaign / "scenes" / "scene_0001.yaml"
    assert yaml_load(filename=str(path)) == scene_document(SEED, 1)
    assert main(["validate", str(path)]) == 0


def test_obstacles_lie_within_15_mm_of_the_method_free_run_and_clear_at_the_start(campaign):
    for i in range(SCENES):
        metrics = json.loads((campaign / "runs" / f"scene_{i:04d}" / "none" /
                              "metrics.json").read_text())
        by_obstacle: dict[str, list[float]] = {}
        for key, distance in metrics["min_distance_by_pair_m"].items():
            by_obstacle.setdefault(key.split("/")[1], []).append(distance)
        assert by_obstacle
        for name, distances in by_obstacle.items():
            assert min(distances) <= GAP_M[1] + 1e-9, (i, name)
        assert min(metrics["initial_distance_by_pair_m"].values()) >= START_CLEARANCE


def test_a_worker_killed_mid_campaign_has_its_runs_redone(campaign, cluster, tmp_path):
    out = tmp_path / "killed"
    shutil.copytree(campaign / "scenes", out / "scenes")
    local, client = cluster
    killed = []

    def kill_a_busy_worker(row, done, total):
        busy = [w for w, keys in client.processing().items() if keys]
        if not killed and busy:
            killed.append(busy[0])
            with contextlib.suppress(Exception):  # the worker dies before it answers
                client.run(os._exit, 1, workers=busy[:1])

    run_campaign(CampaignConfig(out, SCENES, SEED, ["drake_diffik"],
                                scheduler=local.scheduler_address), kill_a_busy_worker)
    assert killed and killed[0] not in client.scheduler_info()["workers"]
    rows = read_rows(out / "results.csv")
    assert len(rows) == SCENES and all(row["status"] == "ok" for row in rows)


class StopAfter:
    def __init__(self, rows: int) -> None:
        self.rows = rows

    def __call__(self, row, done, total):
        if done == self.rows:
            raise KeyboardInterrupt


def test_an_interrupted_campaign_resumes_without_rerunning_finished_rows(campaign, cluster,
                                                                        tmp_path):
    out = tmp_path / "interrupted"
    shutil.copytree(campaign / "scenes", out / "scenes")
    config = CampaignConfig(out, 2, SEED, ["drake_diffik", "drake_diffik_unlimited"],
                            scheduler=cluster[0].scheduler_address)
    with pytest.raises(KeyboardInterrupt):
        run_campaign(config, StopAfter(2))
    before = {(r["scene"], r["method"]): r["finished_utc"] for r in read_rows(out / "results.csv")}
    assert len(before) == 2
    assert main(["campaign", "--out", str(out), "--seed", str(SEED)]) == 2  # needs --resume
    assert main(["campaign", "--out", str(out), "--resume"]) == 2  # seed 0: not this folder's
    # The resume runs on the embedded default: a LocalCluster of --workers processes.
    assert main(["campaign", "--scenes", "2", "--seed", str(SEED), "--methods",
                 "drake_diffik,drake_diffik_unlimited", "--out", str(out), "--resume"]) == 0
    after = {(r["scene"], r["method"]): r["finished_utc"] for r in read_rows(out / "results.csv")}
    assert len(after) == 4
    assert {key: after[key] for key in before} == before
    assert len((out / "results.csv").read_text().splitlines()) == 5


def test_a_cut_short_line_is_dropped_when_the_table_is_read(tmp_path):
    path = tmp_path / "results.csv"
    append_row(path, {"scene": "scene_0000", "method": "none", "status": "ok"})
    with open(path, "a") as stream:
        stream.write("scene_0001,none,3,o")
    assert [r["scene"] for r in read_rows(path)] == ["scene_0000"]
    assert path.read_text().endswith("\n")


def test_presets_the_scenario_rejects_are_skipped_and_bad_arguments_are_one_line(capsys,
                                                                                  tmp_path):
    supported, skipped = default_methods()
    assert set(supported) | set(skipped) == set(FAMILY_METHODS["spheres"])
    assert {"none", "exp_vm5", "exp_vm20", "exp_lambda0.02", "reciprocal", "distance_sum",
            "paper_settings", "drake_diffik"} <= set(supported)
    for arguments in (["--methods", "magnetic"], ["--scenes", "0"], ["--workers", "0"],
                      ["--seed", "x"], ["--methods", "none", "--scheduler", "nonsense://x"]):
        assert main(["campaign", *arguments, "--out", str(tmp_path / "c")]) == 2
        assert len(capsys.readouterr().err.strip().splitlines()) == 1, arguments
    assert main(["validate", "benchmark", "--set", "controller=magic"]) == 2
    assert "controller: must be one of" in capsys.readouterr().err


def test_a_table_of_older_columns_is_rewritten_before_a_row_is_added(tmp_path):
    path = tmp_path / "results.csv"
    path.write_text("scene,method,status\nscene_0000,none,ok\n")
    append_row(path, {"scene": "scene_0001", "method": "none", "status": "ok", "waits": 2})
    rows = read_rows(path)
    assert path.read_text().splitlines()[0] == ",".join(COLUMNS)
    assert [(r["scene"], r["status"], r["waits"]) for r in rows] == [
        ("scene_0000", "ok", ""), ("scene_0001", "ok", "2")]


def test_a_served_person_is_not_put_to_the_static_ik_check():
    """The check searches postures among static spheres; a serving run that stopped short
    (a scaled path, a moving person) is not checked, rather than failing its row."""
    stopped = {"completed": False, "status": "ok"}
    assert path_blocked(load_scenario("serve_still"), stopped) is None


def test_the_failures_count_against_the_scenes_with_a_passage():
    """A scene has a passage when a run of any method succeeded within limits or the posture
    graph found a chain; an arrival through an obstacle proves none. The scenes with
    neither are listed with what the graph tried."""
    def row(scene, method, completed, passage="", success=None, margin="0"):
        return {"scene": scene, "method": method, "within_limits": "true",
                "success_within_limits": completed if success is None else success,
                "completed": completed, "status": "ok", "min_clearance_margin_m": margin,
                "max_path_error_m": "0", "path_passage": passage,
                "path_graph": "3/40 layers, plan 2.0 s"}
    rows = [row("scene_0000", "a", "true"), row("scene_0001", "a", "false", "false"),
            row("scene_0002", "a", "false", "true"), row("scene_0003", "a", "false", "false"),
            row("scene_0004", "a", "false", "false"),
            row("scene_0000", "b", "true"), row("scene_0001", "b", "true"),
            row("scene_0002", "b", "false", "true"), row("scene_0003", "b", "false", "false"),
            row("scene_0004", "b", "true", success="false", margin="-0.05")]
    text = "\n".join(failure_kinds(rows))
    assert "- `a`: 1 of 5 succeed within limits; of the 3 scenes with a passage, 33" in text
    assert "- `b`: 2 of 5 succeed within limits; of the 3 scenes with a passage, 67" in text
    assert "Scenes without a passage (2;" in text
    assert "- scene_0003: 3/40 layers" in text and "- scene_0004: 3/40 layers" in text
    assert "- scene_0001:" not in text


def test_the_meal_section_counts_bites_and_contacts_by_cause(tmp_path):
    """A person run's row carries its bite and its contacts; campaign.md counts them per
    method and lists every contact with its region, speed and force against the limit."""
    contact = {"time_s": 3.81, "pair": "link2/hand_right", "region": "hands and fingers",
               "cause": "person-caused, unavoidable", "relative_speed_m_s": 0.478,
               "estimated_force_n": 96.3, "force_limit_n": 280.0}
    def person(delivered, contacts):
        return {"serving": {"delivered": delivered, "delivery_delay_s": 2.0 if delivered
                            else None, "waits": 1},
                "contact_monitor": {"robot_approach_violations": 0, "contact_list": contacts,
                                    "contacts_by_cause": {
                                        "robot-caused": 0, "person-caused, avoidable": 0,
                                        "person-caused, unavoidable": len(contacts),
                                        "person-caused, intended": 0}}}
    path = tmp_path / "results.csv"
    for scene, delivered, contacts in (("scene_0000", True, []),
                                       ("scene_0001", False, [contact])):
        append_row(path, {"scene": scene, "method": "serve", "status": "ok",
                          "within_limits": True, **meal_cells(person(delivered, contacts))})
    text = "\n".join(meal_section(read_rows(path)))
    assert "| `serve` | 2 | 50 % | 50 % | 2.00 | 100 % | 0 | 0 / 0 / 1 / 0 |" in text
    assert ("scene_0001: 3.81 s link2/hand_right (hands and fingers, person-caused, "
            "unavoidable): 0.48 m/s, 96 N / 280 N") in text
    assert meal_section([{"method": "none", "bite_delivered": ""}]) == []


def test_person_scenes_are_reproducible_feasible_and_run_their_presets(tmp_path, capsys):
    """The "person" family: scene i of seed S is the same file twice, valid, clear of the
    body at the start, a meal; the adversarial family moves at random; their presets are the
    serving ones (DiffIK cannot see a person)."""
    from lwa4_drake.studies.campaign.person_scenes import (
        START_CLEARANCE_M,
        person_scene_document,
    )

    first = person_scene_document(3, 1, "scene_0001")
    assert first == person_scene_document(3, 1, "scene_0001")
    assert first != person_scene_document(3, 2, "scene_0002")
    scenario = scenario_from_document(first, "scene")
    assert scenario.person.enabled and scenario.person.motion == "meal"
    assert scenario.safety.enabled and scenario.safety.pfl and scenario.safety.joint_limits
    adversarial = person_scene_document(3, 1, "scene_0001", "random")
    assert adversarial["person"]["motion"] == "random"
    for family in ("person", "adversarial"):
        supported, skipped = default_methods(family)
        assert supported == list(FAMILY_METHODS[family]) and not skipped
    run = simulate(scenario_from_document(first, "scene", ["duration=0.01"]))
    moving = np.isnan(run.obstacle_centres[:, 0])
    assert run.capsule_distances[0, moving].min() >= START_CLEARANCE_M
    assert main(["campaign", "--family", "person", "--methods", "drake_diffik",
                 "--out", str(tmp_path / "c")]) == 2
    assert "cannot avoid a person" in capsys.readouterr().err


def test_fault_levels_name_their_runs_and_add_their_overrides_after_the_presets():
    from lwa4_drake.studies.campaign.faults import FAULT_LEVELS, with_faults
    from lwa4_drake.studies.campaign.methods import METHODS, method_overrides

    names = with_faults(["exp_vm20+safety+limits"], ["perfect", "default"])
    assert names == ["exp_vm20+safety+limits@perfect", "exp_vm20+safety+limits@default"]
    assert method_overrides(names[1]) == (*METHODS["exp_vm20+safety+limits"],
                                          *FAULT_LEVELS["default"])
    scenario = load_scenario("benchmark", list(method_overrides(names[1])))
    assert scenario.perception.enabled and scenario.model_error.payload_mass == 0.3
    with pytest.raises(ScenarioError, match="unknown level 'fog'"):
        with_faults(["none"], ["fog"])
    with pytest.raises(ScenarioError, match="not supported here"):  # a plan sees the truth
        check_methods(["plan+safety+limits@sensing"])


def test_the_fault_section_counts_violations_on_the_truth(tmp_path):
    from lwa4_drake.studies.campaign.report import fault_section

    rows = [{"scene": f"scene_000{i}", "method": f"exp_vm20+safety+limits@{level}",
             "min_clearance_margin_m": margin, "collided": "false",
             "success_within_limits": "true", "delay_s": "1.0", "max_task_error_m": "0.001",
             "samples_within_activation": "", "clearance_rule_violations": ""}
            for i, (level, margin) in enumerate([("perfect", "0.0"), ("worst", "-0.002"),
                                                 ("worst", "0.001")])]
    text = "\n".join(fault_section(rows))
    assert "| `exp_vm20+safety+limits` | `perfect` | 1 | 0 (0 %) | 0.00 |" in text
    assert "| `exp_vm20+safety+limits` | `worst` | 2 | 1 (50 %) | -2.00 |" in text
    assert fault_section(rows[:0]) == []


def test_the_sweep_figure_is_drawn_only_where_a_sweep_has_two_levels(tmp_path):
    from lwa4_drake.studies.campaign.report import (
        FAULT_FIGURES,
        _fault_figure,
        fault_section,
    )

    def row(level: str, margin: float) -> dict:
        return {"scene": "scene_0000", "method": f"exp_vm20+safety+limits@{level}",
                "min_clearance_margin_m": str(margin), "collided": "false",
                "success_within_limits": "true", "delay_s": "1.0", "max_task_error_m": "0.001",
                "samples_within_activation": "", "clearance_rule_violations": ""}

    alone = [row("sensing", 0.001), row("default", -0.002)]  # no sweep has two of its levels
    _fault_figure(alone, tmp_path)
    assert not (tmp_path / FAULT_FIGURES[0]).exists()
    assert FAULT_FIGURES[0] not in "\n".join(fault_section(alone))
    swept = [*alone, row("latency150", -0.004)]
    _fault_figure(swept, tmp_path)
    assert (tmp_path / FAULT_FIGURES[0]).stat().st_size > 0
    assert f"figures/{FAULT_FIGURES[0]}" in "\n".join(fault_section(swept))


def test_a_run_whose_metrics_failed_is_a_failed_row_and_keeps_its_folder(tmp_path, monkeypatch):
    """run_to_folder reports a step that raised as status "failed" and keeps what it wrote:
    the row carries its message, and the folder keeps the series for a look at it."""
    from lwa4_drake.studies.campaign import execute

    def failing(scenario, folder, **_):
        folder.mkdir(parents=True)
        (folder / execute.SERIES_FILE).write_text("series")
        return {"status": "failed", "message": "writing the series and metrics: ValueError: x"}

    monkeypatch.setattr(execute, "run_to_folder", failing)
    scene = tmp_path / "scene_0000.yaml"
    scene.write_text("name: scene_0000\n")
    row = execute.method_task(str(scene), "serve", str(tmp_path / "runs"))
    assert row["status"] == "error" and "ValueError: x" in row["error"]
    assert (tmp_path / "runs" / "scene_0000" / "serve" / execute.SERIES_FILE).exists()
