"""Named presets: what each sets, the precedence, the campaign built from them, bad names."""

from __future__ import annotations

import dataclasses
from functools import reduce

import numpy as np
import pytest
from pydrake.common.yaml import yaml_dump, yaml_load

from lwa4_drake.cli import main
from lwa4_drake.simulation.scenario import (
    load_scenario,
    resolve,
    scenario_from_document,
    scenario_yaml,
)
from lwa4_drake.simulation.scenario.presets import PRESETS, preset_settings, presets_markdown
from lwa4_drake.simulation.simulate import simulate
from lwa4_drake.studies.campaign.faults import FAULT_LEVELS
from lwa4_drake.studies.campaign.methods import BASE_METHODS, METHODS

#: The campaign's overrides as they were spelt out before the presets, frozen.
OLD_LIMITS = ("safety.enabled=true", "safety.joint_limits=true", "trajectory.time_scaling=true",
              "trajectory.allowed_delay=10.0", "safety.k0=25", "safety.k1=10")
OLD_OBSERVER = ("control.disturbance_observer=0.005",)
OLD_COULOMB = ("control.coulomb_observer=0.005", "safety.position_k0=4.0")
OLD_IDENTIFIED = (*OLD_COULOMB, "control.load_observer=0.2", "safety.robot_margin=0.002",
                  "safety.speed_target=0.9",
                  # (added since: the contact speed rows' share, the limit rows' error)
                  "safety.pfl_speed_target=0.9", "safety.limit_error_time_constant=0.02")
OLD_SENSING = ("perception.enabled=true",)
OLD_WORST_SENSING = (*OLD_SENSING, "perception.latency=0.15", "perception.noise=0.01")
OLD_ARM = ("model_error.payload_mass=0.3", "model_error.friction=true")
SERVING_SCENES = ("serve_lean", "serve_raise_hand", "serve_random", "serve_still",
                  "serve_turn_head", "gen3_serve_lean", "gen3_serve_still")


def _value(scenario, key: str):
    return reduce(getattr, key.split("."), scenario)


def _without_presets(scenario):
    return dataclasses.replace(scenario, presets=[])


def _flat(node, prefix: str = "") -> dict:
    if isinstance(node, dict):
        return {k: v for key, child in node.items() for k, v in _flat(child, f"{prefix}{key}.").items()}
    return {prefix.rstrip("."): node}


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_each_preset_sets_exactly_its_settings(name):
    plain = _flat(dataclasses.asdict(scenario_from_document({}, "plain")))
    scenario = scenario_from_document({}, "preset", presets=[name])
    settings = PRESETS[name].settings
    for key, value in settings.items():
        assert _value(scenario, key) == value, key
    assert scenario.presets == [name]
    changed = {key for key, value in _flat(dataclasses.asdict(scenario)).items()
               if plain[key] != value}
    assert changed - {"presets"} <= set(settings)
    assert changed - {"presets"}, f"{name} sets nothing the defaults do not"


def test_precedence_preset_then_file_then_set_and_later_presets_win():
    document = {"presets": ["limits"], "safety": {"k0": 30.0}}
    scenario = scenario_from_document(document, "mine.yaml", ["safety.k1=5"], ["real_arm"])
    assert scenario.safety.k0 == 30.0  # the file's key over the preset's 25
    assert scenario.safety.k1 == 5.0  # --set over the preset's 10
    assert scenario.safety.joint_limits and scenario.trajectory.time_scaling  # the preset's
    assert scenario.control.load_observer == 0.2  # the preset given after the file's
    assert scenario.presets == ["limits", "real_arm"]
    assert document == {"presets": ["limits"], "safety": {"k0": 30.0}}  # left as it was
    # --set names the presets too, in place of the file's
    assert scenario_from_document(document, "m", ["presets=[]"]).safety.joint_limits is False


def test_the_resolved_yaml_reads_back_as_the_same_scenario_even_where_a_preset_key_was_emptied():
    scenario = load_scenario("serve_still", ["safety.k1=null"])
    assert scenario.safety.k1 is None and scenario.presets == ["limits"]
    text = scenario_yaml(scenario)
    assert text.startswith("# presets applied: limits\n")
    assert scenario_from_document(yaml_load(data=text, private=True), "back") == \
        _without_presets(scenario)


def test_presets_that_set_one_key_take_the_later_value():
    assert preset_settings("safety", "limits") == dict(PRESETS["limits"].settings)


def test_the_recommended_presets_run_as_the_long_set_list_bit_for_bit(tmp_path):
    """benchmark with the presets limits and real_arm named in its file, against today's
    twelve --sets; short (and the allowed delay cut by --set in both, which wins over the
    preset) so that the test is fast."""
    document = yaml_load(filename=str(resolve("benchmark")), private=True)
    path = tmp_path / "recommended.yaml"
    path.write_text(yaml_dump({**document, "presets": ["limits", "real_arm"]}))
    short = ["duration=0.3", "trajectory.allowed_delay=0.1"]
    named = load_scenario(str(path), short)
    spelt = load_scenario("benchmark", [*OLD_LIMITS, *OLD_OBSERVER, *OLD_IDENTIFIED, *short])
    assert _without_presets(named) == spelt
    assert _without_presets(load_scenario(str(path))) == load_scenario(
        "benchmark", [*OLD_LIMITS, *OLD_OBSERVER, *OLD_IDENTIFIED])
    a, b = simulate(named), simulate(spelt)
    assert a.status == b.status == "ok"
    assert a.safety.size and a.path.size  # the filter and the scaled path ran
    logged = [item.name for item in dataclasses.fields(a) if item.name != "wall_time_s"]
    for name in logged:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            assert x.shape == y.shape and np.array_equal(x, y, equal_nan=True), name
        else:
            assert x == y, name


def test_campaign_methods_built_from_presets_are_their_old_overrides():
    for base in ("exp_vm5", "exp_vm20", "exp_lambda0.02", "reciprocal", "distance_sum"):
        assert METHODS[f"{base}+safety"] == (*BASE_METHODS[base], "safety.enabled=true")
    for base in ("exp_vm20", "distance_sum", "none", "exp_vm5"):
        assert METHODS[f"{base}+safety+limits"] == (*BASE_METHODS[base], *OLD_LIMITS)
    assert METHODS["plan+safety+limits"] == (*BASE_METHODS["exp_vm20"], *OLD_LIMITS,
                                             "avoidance.posture_plan=true")
    assert FAULT_LEVELS["default+observer"] == (*OLD_SENSING, *OLD_ARM, *OLD_OBSERVER)
    assert FAULT_LEVELS["default+coulomb"] == (*OLD_SENSING, *OLD_ARM, *OLD_OBSERVER,
                                               *OLD_COULOMB)
    assert FAULT_LEVELS["default+identified"] == (*OLD_SENSING, *OLD_ARM, *OLD_OBSERVER,
                                                  *OLD_IDENTIFIED)
    assert FAULT_LEVELS["worst+identified"] == (*OLD_WORST_SENSING, *OLD_ARM, *OLD_OBSERVER,
                                                *OLD_IDENTIFIED)


@pytest.mark.parametrize("name", SERVING_SCENES)
def test_the_serving_scenes_name_limits_and_load_as_they_spelt_it_out(name):
    scenario = load_scenario(name)
    assert scenario.presets == ["limits"]
    for key, value in PRESETS["limits"].settings.items():
        assert _value(scenario, key) == value, key


def test_an_unknown_preset_is_a_one_line_error(tmp_path, capsys):
    path = tmp_path / "mine.yaml"
    path.write_text("presets: [limits, realarm]\n")
    for command, where in ((["validate", str(path)], f"{path}: presets"),
                           (["validate", "benchmark", "--preset", "realarm"], "--preset"),
                           (["run", "benchmark", "--preset", "realarm", "--out",
                             str(tmp_path / "o")], "--preset")):
        assert main(command) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1, err
        assert f"{where}: unknown preset 'realarm' (known: safety, limits, real_arm)" in err
    assert not (tmp_path / "o").exists()
    path.write_text("presets: limits\n")
    assert main(["validate", str(path)]) == 2
    assert "presets: expected a list" in capsys.readouterr().err


def test_the_markdown_shows_every_setting_of_every_preset(capsys):
    assert main(["presets"]) == 0
    text = capsys.readouterr().out
    assert text == presets_markdown()
    for name, preset in PRESETS.items():
        assert f"### `{name}`" in text
        for key in preset.settings:
            assert f"| `{key}` |" in text
