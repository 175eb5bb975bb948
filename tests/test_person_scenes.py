"""The seated person in whole runs: the filter's clearance to every body part under the
shipped serving scenes, the bite served within the arm's limits and ISO/TS 15066's speeds,
the spoon at the mouth, the look-ahead of a moving body part, and the person's
scenario checks."""

from __future__ import annotations

import numpy as np
import pytest

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.results.metrics import SPOON_TOLERANCE_M, compute_metrics
from lwa4_drake.robot.lwa4 import default_joint_limits
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.simulation.simulate import simulate
from lwa4_drake.studies.campaign.methods import FILTER_OFF

MARGIN_M = 1e-3  # the acceptance: no link nearer a body part than its clearance − 1 mm


SERVED = ("serve_still", "serve_turn_head", "serve_lean", "serve_raise_hand")


@pytest.fixture(scope="module", params=SERVED)
def filtered_run(request):
    scenario = load_scenario(request.param)
    series = simulate(scenario)
    return scenario, series, compute_metrics(series, scenario, default_joint_limits())


def test_the_filter_keeps_every_link_off_every_body_part(filtered_run):
    scenario, series, metrics = filtered_run
    assert series.status == "ok"
    moving = np.isnan(series.obstacle_centres[:, 0])
    assert moving.sum() == 4 * len(scenario.person.parts)
    margin = series.capsule_distances[:, moving] - series.pair_clearances[moving]
    assert margin.min() >= -MARGIN_M
    assert min(p["min_clearance_margin_m"] for p in metrics["person"]["parts"].values()) \
        >= -MARGIN_M
    # the person really came close: the clearance was defended, not idle
    assert metrics["safety_active_s"] > 0.1
    # within the joint speed limits a closing hand can outrun the arm for a few ticks (stage
    # 4: the least violation, which still held the clearance above)
    assert metrics["safety_infeasible_steps"] <= 0.01 * series.t.size


def test_the_bite_is_served_within_the_arms_limits_and_the_standards_speeds(filtered_run):
    """Serving within the limits: within the URDF's limits, never towards a part inside d_s nor
    faster than its region's permissible speed, and the bite delivered (raise_hand: once
    the hand has left the face, after the spoon waited)."""
    scenario, series, metrics = filtered_run
    assert metrics["within_limits"]
    monitor, serving = metrics["person"]["contact_monitor"], metrics["person"]["serving"]
    assert monitor["robot_approach_violations"] == 0 and monitor["contacts"] == 0
    assert serving["delivered"] and serving["delivered_at_s"] <= scenario.run_duration
    if scenario.person.motion == "raise_hand":
        hand_leaves = scenario.person.motion_start + 1.7 + 1.0  # motions.RAISE_HAND
        assert serving["delivered_at_s"] > hand_leaves and serving["waits"] >= 1
    if scenario.person.motion == "still":  # the clearance's soft gains brake the last
        # centimetres before the nose (person/head.py): 1.2 s late (both arrivals within
        # 7.5 mm of the standoff)
        assert serving["waits"] == 0 and serving["delivery_delay_s"] < 1.5


def test_the_spoon_reaches_the_mouth_or_says_who_was_in_the_way(filtered_run):
    _, series, metrics = filtered_run
    spoon = metrics["person"]["spoon"]
    assert spoon["arrival_error_m"] <= SPOON_TOLERANCE_M or "why_not" in spoon


def test_the_separation_monitor_reports_every_part(filtered_run):
    scenario, _, metrics = filtered_run
    monitor = metrics["person"]["separation_monitor"]
    assert set(scenario.person.parts) <= set(monitor["parts"])
    if scenario.person.motion == "still":  # at feeding speeds the spoon stays outside S_p
        # but for the last of its approach before the nose, the nearest part to the tool at
        # the standoff (person/head.py): under a millimetre, for under a quarter second
        assert monitor["worst_margin_m"] > -1e-3
        assert monitor["time_below_protective_distance_s"] < 0.25


def test_the_look_ahead_answers_an_approaching_hand_earlier():
    """Same raise_hand motion, filter off: |g| rises by 30 % of its value at the motion's
    start sooner with τ = 0.3 s than with the static-obstacle law (τ = 0)."""
    def response_time(look_ahead: float) -> float:
        scenario = load_scenario("serve_raise_hand", [
            *FILTER_OFF, "duration=4.6", f"avoidance.look_ahead_time={look_ahead}"])
        series = simulate(scenario)
        g = np.linalg.norm(series.g, axis=1)
        start = scenario.person.motion_start
        base = g[np.searchsorted(series.t, start)]
        # (30 % over its value then: the spoon, near the face's parts, holds |g| near v_m)
        return float(series.t[np.flatnonzero((series.t > start) & (g > 1.3 * base))[0]])

    static, ahead = response_time(0.0), response_time(0.3)
    assert ahead < static - 0.1


@pytest.mark.parametrize("override, message", [
    (["avoidance.distance_model=line"], "must be capsule with a person"),
    (["controller=drake_diffik", "trajectory.return_after=null"], "cannot avoid a person"),
    (["person.parts=[head, tail]"], "person.parts: must be distinct body parts"),
    (["person.max_speed=5.0"], "person.max_speed: must be within 0.05..3.2"),
    (["person.max_speed=0.2"], "person.motion: the raise_hand motion reaches"),
    (["person.seed=-1"], "person.seed: must be >= 0"),
    (["person.tool_head_clearance=0.2"], "must be < safety.activation_distance"),
    (["trajectory.return_after=1.0e+300"], "trajectory.return_after: must be <= 3600"),
    (["person.percentile=p99"], "person.percentile: must be one of p5, p50, p95"),
    (["person.motion=dance"], "person.motion: must be one of"),
    (["person.enabled=false", "safety.pfl=false"], "trajectory.target: mouth needs a person"),
    (["person.enabled=false"], "safety.pfl: power and force limiting bounds the speed"),
    (["trajectory.time_scaling=false"], "trajectory.approach_speed: the slow approach is a cap"),
    (["trajectory.approach_speed=0.5"], "trajectory.approach_speed: must be <= trajectory.peak"),
    (["safety.pfl_face_speed=0"], "safety.pfl_face_speed: must be > 0"),
    (["person.bite_time_budget=-1"], "person.bite_time_budget: must be > 0"),
])
def test_bad_person_settings_are_one_line_errors(override, message):
    with pytest.raises(ScenarioError, match=message.replace("[", r"\[")):
        load_scenario("serve_raise_hand", override)


def _replay_paths(page: str) -> set[str]:
    """The Meshcat paths a replay page draws (its messages are base64 msgpack)."""
    import base64
    import re

    raw = b"".join(base64.b64decode(blob) for blob in re.findall(r"base64,([A-Za-z0-9+/=]+)", page))
    return {p.decode() for p in re.findall(rb"/[a-z_]+(?:/[A-Za-z0-9_\.]+)+", raw)}


def test_replays_show_the_person_and_do_not_mix(tmp_path):
    """The person's parts are drawn, and the next replay in the process (one shared Meshcat,
    replay.replay_meshcat) has none of them."""
    from lwa4_drake.results.replay import write_replay

    served = load_scenario("serve_raise_hand", ["duration=0.2"])
    write_replay(simulate(served), served, tmp_path / "served.html")
    plain = load_scenario("benchmark", ["duration=0.2"])
    write_replay(simulate(plain), plain, tmp_path / "plain.html")
    served_paths = _replay_paths((tmp_path / "served.html").read_text())
    plain_paths = _replay_paths((tmp_path / "plain.html").read_text())
    assert "/drake/visualizer/hand_right/person_hand_right" in served_paths
    assert "/critical/link2_hand_right/band0" in served_paths
    assert {"/person_state/hand_right/near", "/person_state/head/contact"} <= served_paths
    assert not any("hand_right" in path for path in plain_paths)
    assert "/critical/link2_ob/band0" in plain_paths


def test_a_body_part_is_near_within_the_activation_distance_and_in_contact_inside_a_link():
    from lwa4_drake.results.replay import person_states

    scenario = load_scenario("serve_still", ["duration=0.05"])
    series = simulate(scenario)
    k = series.pair_keys.index("link3/hand_right")
    series.capsule_distances = series.capsule_distances.copy()
    series.capsule_distances[:, k] = np.linspace(0.3, -0.01, series.t.size)
    states = person_states(series, scenario)["hand_right"]
    nearest = series.capsule_distances[:, series.body_part_pairs][
        :, [key.endswith("/hand_right") for key in series.body_part_keys]].min(axis=1)
    assert list(states[nearest >= 0.15]) == [""] * int((nearest >= 0.15).sum())
    assert set(states[(nearest < 0.15) & (nearest >= 0)]) == {"near"}
    assert states[-1] == "contact"
    assert set(person_states(series, scenario)) == set(scenario.person.parts)


def test_a_replay_off_the_main_thread_is_a_reported_failure_not_a_crash(tmp_path):
    """Drake's Meshcat is bound to its thread: run_to_folder from a worker thread keeps the
    series and metrics and says why there is no replay."""
    import json
    import threading

    from lwa4_drake.results.run_folder import run_to_folder

    result = {}
    worker = threading.Thread(target=lambda: result.update(run_to_folder(
        load_scenario("benchmark", ["duration=0.05"]), tmp_path / "o", figures=False)))
    worker.start()
    worker.join()
    assert result["status"] == "failed" and "main thread" in result["message"]
    assert json.loads((tmp_path / "o" / "metrics.json").read_text())["status"] == "failed"
    assert (tmp_path / "o" / "timeseries.npz").exists()
