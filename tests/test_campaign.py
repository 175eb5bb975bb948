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
