"""The campaign for another arm: the reachable shell comes from
the plant (the LWA4's is the one its scenes were always drawn in, to the bit), a Gen3 scene
names its robot, runs in the Gen3's shell and places its spheres beside the Gen3's links,
its person scenes start from its own serving scene, and the report names the arm."""

from __future__ import annotations

import numpy as np
import pytest

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.common.yaml_input import load_yaml_file
from lwa4_drake.robot.arm import robot
from lwa4_drake.simulation.scenario import resolve, scenario_from_document
from lwa4_drake.simulation.simulate import simulate
from lwa4_drake.studies.campaign.execute import CampaignConfig, run_campaign
from lwa4_drake.studies.campaign.person_scenes import person_scene_document
from lwa4_drake.studies.campaign.report import write_report
from lwa4_drake.studies.campaign.scenes import (
    link_axes,
    placement_links,
    reachable_shell,
    scene_document,
)
from lwa4_drake.studies.campaign.table import COLUMNS


def test_the_lwa4s_shell_is_the_one_its_scenes_were_drawn_in():
    shell = reachable_shell(robot("lwa4"))
    assert shell.shoulder.tolist() == [0.0, 0.0, 0.3]
    assert (shell.inner, shell.outer, shell.end) == (0.25, 0.70, 0.65)
    assert placement_links(robot("lwa4")) == [2, 3]


def test_the_gen3s_shell_is_its_own():
    shell = reachable_shell(robot("kinova_gen3"))
    assert shell.shoulder.tolist() == [0.0, -0.005, 0.285]  # joint 2, 0.28481 m up
    assert (shell.inner, shell.outer, shell.end) == (0.31, 0.87, 0.80)  # of its 0.903 m
    assert placement_links(robot("kinova_gen3")) == [2, 3]  # upper arm, forearm


def test_a_gen3_scene_runs_in_its_shell_beside_its_links():
    document = scene_document(0, 0, "kinova_gen3")
    assert document["robot"] == "kinova_gen3"
    free = simulate(scenario_from_document({**document, "obstacles": []}, "method-free"))
    shell = reachable_shell(robot("kinova_gen3"))
    assert free.status == "ok" and shell.holds(free.x_desired)
    axes = link_axes(free.q, "kinova_gen3")
    for obstacle in document["obstacles"]:  # nearest to the upper arm or the forearm
        gaps = [axes.capsule_distance(sample, np.array(obstacle["position"]),
                                      obstacle["radius"]).min() for sample in range(len(free.t))]
        assert min(gaps) <= 0.015 + 1e-9


def test_the_report_names_the_arm(tmp_path):
    row = {column: "" for column in COLUMNS} | {
        "scene": "scene_0000", "method": "exp_vm20+safety+limits", "status": "ok",
        "success": "true", "success_within_limits": "true", "min_capsule_distance_m": "0.02"}
    text = write_report([row], tmp_path, "kinova_gen3").read_text()
    assert "The arm: `kinova_gen3`." in text
    assert "succeed within the kinova_gen3's limits" in text


def test_a_campaign_of_an_unknown_robot_is_one_line(tmp_path):
    with pytest.raises(ScenarioError, match="--robot: 'nope' is neither"):
        run_campaign(CampaignConfig(tmp_path, 1, methods=["none"], robot="nope"))


def test_the_gen3s_person_scenes_are_drawn_from_its_serving_scene():
    document = person_scene_document(3, 1, "scene_0001", "meal", "kinova_gen3")
    assert document["robot"] == "kinova_gen3" and document["person"]["motion"] == "meal"
    assert document["q0_deg"] == load_yaml_file(resolve("gen3_serve_still"))["q0_deg"]
    with pytest.raises(ScenarioError, match="the robot 'mine.robot.yaml' has none"):
        person_scene_document(3, 1, "scene_0001", "meal", "mine.robot.yaml")
