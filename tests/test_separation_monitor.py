"""ISO/TS 15066 speed-and-separation monitor: S_p terms, the stopping model, margins, metrics."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant

from lwa4_drake.person.contact_monitor import ApproachSpeeds
from lwa4_drake.person.separation_monitor import (
    MonitorParameters,
    monitor_separation,
    separation_metrics,
    stopping_time,
)
from lwa4_drake.results.figures import separation_figure
from lwa4_drake.robot.lwa4 import add_lwa4, arm_plant, joint_limits, q0

PARAMETERS = MonitorParameters()
CONSTANT = (PARAMETERS.intrusion_distance + PARAMETERS.human_uncertainty
            + PARAMETERS.robot_uncertainty)


@pytest.fixture(scope="module")
def plant():
    plant = MultibodyPlant(0.0)
    add_lwa4(plant)
    plant.Finalize()
    return plant


def hand_deceleration(plant, q: np.ndarray) -> np.ndarray:
    """alpha_j = (tau_max - |holding torque|) / M_jj, the holding torque being -tau_g."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    holding = -plant.CalcGravityGeneralizedForces(context)
    return (joint_limits(plant).effort - np.abs(holding)) / np.diag(plant.CalcMassMatrix(context))


def still_arm(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.tile(q0(), (t.size, 1)), np.zeros((t.size, 7))


def one_pair(t, d, robot_speed, human_speed, parameters=PARAMETERS, qdot=None, plant=None):
    plant = arm_plant() if plant is None else plant
    q, still = still_arm(t)
    columns = [np.broadcast_to(np.asarray(a, dtype=float), t.shape)[:, None]
               for a in (d, robot_speed, human_speed)]
    return monitor_separation(t, q, still if qdot is None else qdot, *columns, ["link2/head"],
                              parameters, plant)


def test_terms_of_a_still_robot_match_hand_computation():
    t = np.linspace(0.0, 1.0, 11)
    result = one_pair(t, 0.4, 0.0, 0.8)
    np.testing.assert_allclose(result.stopping_time, 0.0)
    np.testing.assert_allclose(result.robot_term, 0.0)
    np.testing.assert_allclose(result.stopping_distance, 0.0)
    np.testing.assert_allclose(result.human_term, 0.8 * PARAMETERS.reaction_time)
    np.testing.assert_allclose(result.protective_distance,
                               0.8 * 0.1 + 0.0 + 0.02 + 0.001, rtol=1e-12)


def test_terms_of_a_moving_robot_match_hand_computation(plant):
    t = np.linspace(0.0, 1.0, 5)
    qdot = np.zeros((t.size, 7))
    qdot[:, 1] = -0.3
    v_r, v_h = 0.25, 0.6
    parameters = replace(PARAMETERS, intrusion_distance=0.01)
    result = one_pair(t, 0.4, v_r, v_h, parameters, qdot, plant)
    t_s = 0.3 / hand_deceleration(plant, q0())[1]
    t_r = parameters.reaction_time
    np.testing.assert_allclose(result.stopping_time, t_s, rtol=1e-12)
    np.testing.assert_allclose(result.human_term, v_h * (t_r + t_s), rtol=1e-12)
    np.testing.assert_allclose(result.robot_term, v_r * t_r, rtol=1e-12)
    np.testing.assert_allclose(result.stopping_distance, v_r * t_s / 2, rtol=1e-12)
    np.testing.assert_allclose(result.protective_distance,
                               v_h * (t_r + t_s) + v_r * t_r + v_r * t_s / 2 + 0.031, rtol=1e-12)


def test_stopping_time_is_zero_at_rest(plant):
    q, qdot = still_arm(np.zeros(3))
    np.testing.assert_array_equal(stopping_time(plant, q, qdot), 0.0)


@pytest.mark.parametrize("joint", range(7))
def test_stopping_time_of_one_moving_joint(plant, joint):
    """At a configuration and its mirror -q, where gravity torques change sign."""
    rng = np.random.default_rng(joint)
    base = q0() + rng.uniform(-0.5, 0.5, 7)
    q = np.stack([base, -base])
    qdot = np.zeros((2, 7))
    qdot[:, joint] = (-1) ** joint * 0.7 * joint_limits(plant).velocity[joint]
    expected = [abs(qdot[k, joint]) / hand_deceleration(plant, q[k])[joint] for k in range(2)]
    np.testing.assert_allclose(stopping_time(plant, q, qdot), expected, rtol=1e-12)


def test_stopping_time_flags_effort_that_cannot_hold_gravity(plant):
    q, qdot = still_arm(np.zeros(2))
    qdot[:, 1] = 0.1  # joint 2 holds about 14 N m at q0; 1 % of 216 N m cannot
    weak = replace(PARAMETERS, braking_effort_fraction=0.01, min_deceleration=0.5)
    result = monitor_separation(np.array([0.0, 0.1]), q, qdot, np.ones((2, 1)), np.zeros((2, 1)),
                                np.zeros((2, 1)), ["link2/head"], weak, plant)
    assert result.effort_short[:, 1].all()
    np.testing.assert_allclose(result.stopping_time, 0.1 / 0.5)
    assert separation_metrics(result)["samples_effort_cannot_hold_gravity"] == 2


def test_closing_approach_matches_closed_form():
    """A part at 0.5 m closing at 0.5 m/s past a still robot: d = 0.5 - 0.5 t is below
    S_p = 0.5 T_r + C + Z_d + Z_r from t* = (0.5 - S_p) / 0.5 on."""
    dt = 1e-3
    t = np.arange(0.0, 1.0 + dt / 2, dt)
    result = one_pair(t, 0.5 - 0.5 * t, 0.0, 0.5)
    s_p = 0.5 * PARAMETERS.reaction_time + CONSTANT
    t_star = (0.5 - s_p) / 0.5
    metrics = separation_metrics(result)
    below = metrics["time_below_protective_distance_s"]
    assert below == pytest.approx(t[-1] - t_star, abs=1.001 * dt)
    assert below == pytest.approx(np.count_nonzero(t > t_star + 1e-12) * dt, rel=1e-9)
    assert metrics["parts"]["head"]["time_below_protective_distance_s"] == below
    assert metrics["worst_margin_m"] == pytest.approx(0.5 - 0.5 * t[-1] - s_p, abs=1e-12)
    assert metrics["time_of_worst_margin_s"] == pytest.approx(t[-1])
    assert metrics["worst_part"] == "head"


def test_receding_speeds_do_not_lower_protective_distance():
    """Receding (negative) speeds count as zero: S_p is its constant terms, so only
    d < C + Z_d + Z_r is below."""
    dt = 1e-3
    t = np.arange(0.0, 1.0 + dt / 2, dt)
    result = one_pair(t, 0.5 - 0.5 * t, -0.4, -0.5)
    np.testing.assert_allclose(result.protective_distance, CONSTANT, rtol=1e-12)
    below = separation_metrics(result)["time_below_protective_distance_s"]
    assert below == pytest.approx(t[-1] - (0.5 - CONSTANT) / 0.5, abs=1.001 * dt)


def test_grouping_by_part_takes_the_least_over_links():
    t = np.linspace(0.0, 1.0, 6)
    q, qdot = still_arm(t)
    keys = ["link1/head", "link2/head", "link3/torso", "link2/ob1", "link4/torso"]
    d = np.column_stack([0.30 + 0 * t, 0.20 + 0.1 * t, 0.50 + 0 * t, 0.40 + 0 * t,
                         0.60 - 0.2 * t])
    # link1/head approaches fast: its margin is the least although link2/head is closer.
    human = np.column_stack([1.5 + 0 * t, 0 * t, 0 * t, 0 * t, 0 * t])
    result = monitor_separation(t, q, qdot, d, np.zeros_like(d), human, keys, PARAMETERS,
                                arm_plant())
    assert result.parts == ["head", "torso", "ob1"]
    np.testing.assert_allclose(result.part_separation,
                               np.column_stack([np.minimum(d[:, 0], d[:, 1]),
                                                np.minimum(d[:, 2], d[:, 4]), d[:, 3]]))
    margin = d - result.protective_distance
    np.testing.assert_allclose(result.part_margin,
                               np.column_stack([np.minimum(margin[:, 0], margin[:, 1]),
                                                np.minimum(margin[:, 2], margin[:, 4]),
                                                margin[:, 3]]))
    np.testing.assert_allclose(result.part_margin[:, 0], 0.30 - 1.5 * 0.1 - CONSTANT)
    np.testing.assert_allclose(result.part_protective_distance,
                               result.part_separation - result.part_margin)


def test_constant_human_speed_replaces_logged_speeds():
    t = np.linspace(0.0, 1.0, 11)
    logged = np.sin(7 * t)  # approaching and receding; the override ignores it
    result = one_pair(t, 0.4, 0.0, logged, replace(PARAMETERS, human_speed=1.6))
    np.testing.assert_allclose(result.human_speed, 1.6)
    np.testing.assert_allclose(result.protective_distance, 1.6 * 0.1 + CONSTANT, rtol=1e-12)
    with pytest.raises(ValueError, match="human_speed"):
        MonitorParameters(human_speed=-1.0)


def test_metrics_are_json_and_durations_use_median_spacing():
    t = np.concatenate([np.arange(0.0, 0.5, 0.01), [0.5, 0.7]])  # one long gap, median 0.01
    late = t >= 0.3
    d = np.where(late, 0.0, 0.5)
    result = one_pair(t, d, 0.0, 0.0)
    metrics = separation_metrics(result)
    json.dumps(metrics, allow_nan=False)
    assert metrics["sample_spacing_s"] == pytest.approx(0.01)
    assert metrics["time_below_protective_distance_s"] == pytest.approx(late.sum() * 0.01)
    head = metrics["parts"]["head"]
    assert head["min_separation_m"] == 0.0
    assert head["worst_margin_m"] == pytest.approx(-CONSTANT)
    assert head["time_of_worst_margin_s"] == pytest.approx(0.3)
    assert metrics["parameters"]["reaction_time"] == PARAMETERS.reaction_time


def test_figure_writes_a_png(tmp_path):
    t = np.linspace(0.0, 1.0, 50)
    q, qdot = still_arm(t)
    keys = [f"link{k}/{part}" for k in (1, 2) for part in
            ("head", "torso", "hand_left", "hand_right", "upper_arm_right", "ob1")]
    d = 0.5 - 0.4 * t[:, None] + 0.02 * np.arange(len(keys))
    speed = np.full_like(d, 0.4)
    result = monitor_separation(t, q, qdot, d, speed, speed, keys, PARAMETERS, arm_plant())
    approach = ApproachSpeeds(t, result.parts, speed[:, :len(result.parts)],
                              np.where(d[:, :len(result.parts)] < 0.15, 0.06, np.nan))
    for drawn in (None, approach):
        path = separation_figure(result, tmp_path / "separation.png", approach=drawn)
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size > 1000
