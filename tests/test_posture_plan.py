"""The posture plan (simulation/posture_plan.py): its postures keep what they promise, the
guide adds exactly its pull, the capped schedule stays under the cap and still arrives, and
on a campaign scene where the escape velocity deadlocks between two spheres the plan takes
the arm through within the limits."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.control.objective.guide import SPEED_FRACTION, PostureGuide, PosturePlan
from lwa4_drake.control.path_scaling import PATH_STATE_SIZE, ScaledPath, SpeedCap
from lwa4_drake.robot.lwa4 import default_joint_limits
from lwa4_drake.simulation.diagram import line_displacement
from lwa4_drake.simulation.posture_plan import CHAINS, MAX_STEP_RAD, plan_postures
from lwa4_drake.simulation.posture_search import PostureSearch
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.studies.campaign.methods import METHODS
from lwa4_drake.studies.campaign.scenes import write_scene
from tests.test_limits_and_scaling import PERIOD, Echo, run_path

N = 7
#: Campaign scene 80 of seed 0: link 2 between two spheres; the escape velocity stops there.
PINCH_SCENE = 80


def pinch_scene(folder: Path, method: str):
    return load_scenario(str(write_scene(0, PINCH_SCENE, folder)), list(METHODS[method]))


def test_planned_postures_put_the_tip_on_the_path_clear_of_the_spheres(tmp_path):
    scenario = pinch_scene(tmp_path, "plan+safety+limits")
    search = PostureSearch(scenario)
    q0 = scenario.q0
    tip0 = search.chain(q0, np.zeros(N)).tip
    displacement = line_displacement(scenario, tip0)
    # the quick chain hugs the spheres into the pinch; the clear one keeps away and passes
    assert not plan_postures(scenario, tip0, displacement, search).complete
    plan = plan_postures(scenario, tip0, displacement, search, *CHAINS[1])
    assert plan.complete and plan.arc[-1] == pytest.approx(np.linalg.norm(displacement))
    assert np.array_equal(plan.postures[0], q0)
    assert np.abs(np.diff(plan.postures, axis=0)).max() <= MAX_STEP_RAD
    u = displacement / np.linalg.norm(displacement)
    for s, q, margin in zip(plan.arc[1:], plan.postures[1:], plan.margins[1:], strict=True):
        assert search.chain(q, np.zeros(N)).tip == pytest.approx(tip0 + s * u, abs=2e-4)
        assert search.margin(q) >= margin - 2e-4
        assert np.all(q >= search.lower) and np.all(q <= search.upper)


def test_a_weighted_posture_is_the_nearest_in_its_own_metric(tmp_path):
    """The plan's metric Σ w_j Δq_j², w_j = (min v / v_j)²: the weighted search's posture is
    no farther from the seed in that metric than the unweighted one's, and the unweighted
    one no farther in the plain metric; both put the tip at the point."""
    scenario = pinch_scene(tmp_path, "plan+safety+limits")
    search = PostureSearch(scenario)
    q0 = scenario.q0
    point = search.chain(q0, np.zeros(N)).tip + np.array([0.03, -0.02, 0.02])
    weights = (search.joint_speeds.min() / search.joint_speeds) ** 2
    plain, weighted = search.posture(point, q0), search.posture(point, q0, weights=weights)
    assert plain is not None and weighted is not None
    for q in (plain, weighted):
        assert search.chain(q, np.zeros(N)).tip == pytest.approx(point, abs=1e-4)
    assert (weighted - q0) @ (weights * (weighted - q0)) <= \
        (plain - q0) @ (weights * (plain - q0)) + 1e-8
    assert (plain - q0) @ (plain - q0) <= (weighted - q0) @ (weighted - q0) + 1e-8
    assert not np.allclose(plain, weighted, atol=1e-3)  # the metric matters here


def test_a_held_tip_is_a_plan_of_q0_alone_that_pulls_nowhere():
    scenario = load_scenario("benchmark", ["safety.enabled=true", "trajectory.time_scaling=true",
                                           "avoidance.posture_plan=true",
                                           "trajectory.displacement=[0, 0, 0]"])
    search = PostureSearch(scenario)
    q0 = scenario.q0
    plan = plan_postures(scenario, search.chain(q0, np.zeros(N)).tip, np.zeros(3), search)
    assert plan.complete and plan.arc.tolist() == [0.0] and plan.at(0.0) is None
    path = ScaledPath(np.zeros(3), np.zeros(3), 0.2, 0.5, speed_cap=SpeedCap(
        plan.arc, plan.speed_cap(default_joint_limits().velocity)))
    assert path.allowed_speed(0.0) == 0.2


def test_the_plan_interpolates_and_caps_the_path_speed_to_its_joint_rates():
    rng = np.random.default_rng(3)
    plan = PosturePlan(np.array([0.0, 0.1, 0.15, 0.3]), rng.normal(size=(4, N)) * 0.1,
                       np.zeros(4), True)
    q, rate = plan.at(0.12)
    step = 1e-6
    assert rate == pytest.approx((plan.at(0.12 + step)[0] - plan.at(0.12 - step)[0])
                                 / (2 * step), rel=1e-6)
    assert plan.at(0.1)[0] == pytest.approx(plan.postures[1]) and plan.at(0.31) is None
    speeds = default_joint_limits().velocity
    cap = plan.speed_cap(speeds)
    for k in range(3):  # at the cap, the fastest joint of the segment runs at the fraction
        rates = np.abs(plan.postures[k + 1] - plan.postures[k]) / np.diff(plan.arc)[k]
        assert (cap[k] * rates / speeds).max() == pytest.approx(SPEED_FRACTION)


def test_the_guide_puts_the_plans_pull_in_place_of_g_and_passes_g_past_its_end():
    plan = PosturePlan(np.array([0.0, 0.2]), np.vstack([np.zeros(N), np.full(N, 0.4)]),
                       np.zeros(2), False)
    gain, size = 5.0, 2 * N + 3
    guide = PostureGuide(plan, gain, size)
    context = guide.CreateDefaultContext()
    objective = np.arange(size, dtype=float)
    q, qdot = np.full(N, 0.05), np.full(N, 0.1)
    guide.objective_port.FixValue(context, objective)
    guide.state_port.FixValue(context, np.concatenate([q, qdot]))
    s, s_dot, s_ddot = 0.1, 0.05, -0.2
    path = np.zeros(PATH_STATE_SIZE)
    path[:3] = s, s_dot, s_ddot
    guide.path_port.FixValue(context, path)
    out = guide.GetOutputPort("objective").Eval(context)
    rate = np.full(N, 2.0)  # 0.4 rad over 0.2 m
    assert out[:N] == pytest.approx(rate * s_dot + gain * (0.2 - q))
    assert out[N:2 * N] == pytest.approx(rate * s_ddot + gain * (rate * s_dot - qdot))
    assert np.array_equal(out[2 * N:], objective[2 * N:])
    path[0] = 0.25
    guide.path_port.FixValue(context, path)
    assert np.array_equal(guide.GetOutputPort("objective").Eval(context), objective)


def test_the_guides_g_dot_is_the_rate_of_its_g_along_a_motion():
    rng = np.random.default_rng(8)
    plan = PosturePlan(np.array([0.0, 0.1, 0.3]), rng.normal(size=(3, N)) * 0.3,
                       np.zeros(3), True)
    size = 2 * N
    guide = PostureGuide(plan, 4.0, size)
    context = guide.CreateDefaultContext()
    guide.objective_port.FixValue(context, np.zeros(size))
    q0, qdot0, qddot = (rng.normal(size=N) * 0.2 for _ in range(3))
    s0, s_dot0, s_ddot = 0.15, 0.05, -0.1  # inside the second segment throughout

    def out(t):
        path = np.zeros(PATH_STATE_SIZE)
        path[:3] = s0 + s_dot0 * t + 0.5 * s_ddot * t * t, s_dot0 + s_ddot * t, s_ddot
        guide.path_port.FixValue(context, path)
        guide.state_port.FixValue(context, np.concatenate(
            [q0 + qdot0 * t + 0.5 * qddot * t * t, qdot0 + qddot * t]))
        return guide.GetOutputPort("objective").Eval(context).copy()

    step = 1e-5
    rate = (out(step)[:N] - out(-step)[:N]) / (2 * step)
    assert out(0.0)[N:] == pytest.approx(rate, rel=1e-6, abs=1e-8)


def test_a_capped_schedule_stays_under_the_cap_and_still_arrives():
    cap = SpeedCap(np.array([0.0, 0.1, 0.12, 0.3]), np.array([0.2, 0.01, 0.2]))
    capped = ScaledPath(np.zeros(3), np.array([0.3, 0.0, 0.0]), 0.2, 0.5, 0.0,
                        speed_cap=cap)
    free = ScaledPath(np.zeros(3), np.array([0.3, 0.0, 0.0]), 0.2, 0.5, 0.0)
    nodes = cap.speeds(0.2, 0.5, 0.3)
    assert nodes[-1] == 0.0 and np.all(nodes[:-1] ** 2 <= nodes[1:] ** 2 + 2 * 0.5
                                       * np.diff(cap.arc) + 1e-12)
    _, state, _ = run_path(capped, 12.0, Echo())
    s, s_dot = state[:, 0], state[:, 1]
    on_slow_segment = (s > 0.1 + 1e-4) & (s < 0.12)
    assert on_slow_segment.any() and s_dot[on_slow_segment].max() <= 0.01 * 1.02
    assert np.all(s_dot <= 0.2 + 1e-9) and np.all(np.diff(s) >= -1e-12)
    assert s[-1] == pytest.approx(0.3, abs=1e-9)
    arrival = np.flatnonzero(s >= 0.3 - 1e-9)[0] * PERIOD
    assert arrival > free.nominal_arrival + 1.0  # 2 cm at 1 cm/s, where it ran at 20


def test_where_the_escape_velocity_deadlocks_the_plan_takes_the_arm_through(tmp_path):
    from lwa4_drake.results.run_folder import run_to_folder

    metrics = {}
    for method in ("exp_vm20+safety+limits", "plan+safety+limits"):
        scenario = pinch_scene(tmp_path, method)
        metrics[method] = run_to_folder(scenario, tmp_path / method.replace("+", "_"),
                                        replay=False, figures=False)
    assert not metrics["exp_vm20+safety+limits"]["completed"]  # stopped short at d_s
    planned = metrics["plan+safety+limits"]
    assert planned["status"] == "ok" and planned["completed"]
    assert planned["min_clearance_margin_m"] >= -1e-3 and planned["within_limits"]
    assert planned["max_path_error_m"] < 1e-3 and planned["posture_plan_complete"]


@pytest.mark.parametrize("overrides, why", [
    (["safety.enabled=true"], "trajectory.time_scaling"),
    (["safety.enabled=true", "trajectory.time_scaling=true", "trajectory.return_after=1"],
     "the way out"),
    (["safety.enabled=true", "trajectory.time_scaling=true", "control.active_joints=[1, 2, 3, "
      "4, 5, 6]"], "every joint active"),
    (["safety.enabled=true", "trajectory.time_scaling=true", "control.task_axes=[x, y]"],
     "three task axes"),
    (["safety.enabled=true", "trajectory.time_scaling=true", "controller=drake_diffik"],
     "drake_diffik"),
])
def test_a_plan_the_scenario_cannot_follow_is_refused_in_one_line(overrides, why):
    with pytest.raises(ScenarioError, match=why) as error:
        load_scenario("benchmark", [*overrides, "avoidance.posture_plan=true"])
    assert "\n" not in str(error.value)
