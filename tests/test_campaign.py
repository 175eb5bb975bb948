"""Campaigns: scene generation, method presets, the Dask execution, the DiffIK peer."""

from __future__ import annotations

import pytest
from pydrake.common.yaml import yaml_load

from lwa4_drake.scenario import load_scenario, scenario_from_document, shipped_scenarios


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
    from lwa4_drake.simulate import simulate

    return simulate(load_scenario("benchmark", ["controller=drake_diffik", "duration=2.0",
                                                SPHERE_ON_THE_PATH, *overrides]))


def test_drake_diffik_tracks_the_task_and_keeps_its_safety_distance(capfd):
    import numpy as np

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
