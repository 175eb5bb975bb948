"""The joint limit rows under a model that is not exact: a hand-computed acceleration error
leaves the barriers past the limits by ε/k₀ and ε/k_v, and the error the filter measures
holds them (control/safety/acceleration_error.py, control/safety/limits.py)."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from lwa4_drake.control.safety.acceleration_error import measured_error
from lwa4_drake.control.safety.limits import joint_position_rows, joint_speed_rows
from lwa4_drake.simulation.scenario import load_scenario
from tests.conftest import make_filter_rig

PERIOD = 1e-3
#: The real_arm preset's barrier gains and speed target, and the LWA4's joint 5 (rad/s).
K0, K1, KV, TARGET, V_MAX = 4.0, 8.0, 20.0, 0.9, 0.436
UPPER = 1.0


def _filtered(q: float, qdot: float, nominal: float, error: float) -> float:
    """The one joint's q̈: the nominal one changed as little as its four rows allow (for a
    single variable, the tightest row of each side)."""
    C, d = np.zeros((4, 1)), np.zeros(4)
    active, acc, estimate = np.array([0]), np.array([nominal]), np.array([error])
    r = joint_speed_rows(C, d, 0, acc, np.array([qdot]), active, np.array([TARGET * V_MAX]),
                         KV, estimate)
    joint_position_rows(C, d, r, acc, np.array([q]), np.array([qdot]), active,
                        np.array([-UPPER]), np.array([UPPER]), K0, K1, estimate)
    highest = min(-d[i] for i in range(4) if C[i, 0] < 0)  # C = −1: Δ <= −d
    lowest = max(d[i] for i in range(4) if C[i, 0] > 0)  # C = +1: Δ >= d
    return nominal + min(max(0.0, lowest), highest)


def _drive(epsilon: float, time_constant: float | None, duration: float = 8.0):
    """A joint commanded at +2 rad/s² towards its upper limit, realizing q̈ + ε; the rows on
    the measured error (time constant, s) or on none. (q, q̇) over time."""
    q, qdot, estimate = 0.0, 0.0, 0.0
    gain = 0.0 if time_constant is None else PERIOD / time_constant
    previous = None
    trace = []
    for _ in range(int(duration / PERIOD)):
        if previous is not None:
            estimate = float(measured_error(np.array([estimate]), np.array([qdot]),
                                            np.array([previous[0]]), np.array([previous[1]]),
                                            PERIOD, gain)[0])
        command = _filtered(q, qdot, 2.0, estimate)
        previous = (qdot, command)
        realized = command + epsilon
        q += qdot * PERIOD + 0.5 * realized * PERIOD**2
        qdot += realized * PERIOD
        trace.append((q, qdot))
    return np.array(trace)


def test_a_steady_error_leaves_the_barriers_past_the_limits_as_the_hand_computation_says():
    """Without the measured error, ε = 1 rad/s² towards the limit leaves the speed at
    target·v_max + ε/k_v and the position at the range's end + ε/k₀ (the barriers'
    equilibria under ε: 0.05 rad/s and 0.25 rad; the slow pole, −0.54/s, takes its time)."""
    epsilon = 1.0
    trace = _drive(epsilon, None, duration=16.0)
    assert trace[:, 1].max() == pytest.approx(TARGET * V_MAX + epsilon / KV, rel=0.02)
    assert trace[-1, 0] - UPPER == pytest.approx(epsilon / K0, rel=0.02)


@pytest.mark.parametrize("epsilon", [1.0, -1.0, 0.0])
def test_the_measured_error_holds_the_speed_target_and_the_range(epsilon):
    """With the error measured (20 ms) the same joint stays within the speed target and
    the range, whatever the error's sign. An error away from the limit loosens no row: the
    joint then settles |ε|/k₀ short of the limit, where its row holds it on the model."""
    trace = _drive(epsilon, 0.02, duration=16.0)
    assert trace[:, 1].max() <= TARGET * V_MAX + 2e-3
    assert trace[:, 0].max() <= UPPER + 1e-3
    assert trace[-1, 0] == pytest.approx(UPPER - max(-epsilon, 0.0) / K0, abs=5e-3)


def test_an_error_away_from_a_limit_loosens_no_row():
    """max(ε̂, 0) on the upper rows, min(ε̂, 0) on the lower: each row is the exact model's
    or tighter."""
    rng = np.random.default_rng(3)
    n, active = 7, np.arange(7)
    acc, q, qdot = rng.uniform(-2, 2, n), rng.uniform(-1, 1, n), rng.uniform(-0.3, 0.3, n)
    lower, upper, limits = -np.full(n, 2.0), np.full(n, 2.0), np.full(n, 0.4)

    def rows(error):
        C, d = np.zeros((4 * n, n)), np.zeros(4 * n)
        r = joint_speed_rows(C, d, 0, acc, qdot, active, limits, KV, error)
        joint_position_rows(C, d, r, acc, q, qdot, active, lower, upper, K0, K1, error)
        return d

    exact, error = rows(np.zeros(n)), rng.uniform(-3, 3, n)
    tightened = rows(error) - exact  # C x >= d: a larger d is a tighter row
    upper_rows = np.r_[0:2 * n:2, 2 * n:4 * n:2]
    lower_rows = upper_rows + 1
    np.testing.assert_allclose(tightened[upper_rows], np.tile(np.maximum(error, 0.0), 2))
    np.testing.assert_allclose(tightened[lower_rows], np.tile(-np.minimum(error, 0.0), 2))


def test_the_filter_block_measures_the_error_the_arm_realized():
    """The block keeps the q̈ the plant has on the model at the torque it sent (the
    gravity-only law's −M⁻¹Cq̇ included, a torque beyond an effort clipped as the plant clips
    it) and, a period later, low-passes the realized acceleration's difference from it:
    ε̂ = (h/T) ε after one period of a realized ε."""
    from lwa4_drake.control.law.system import model_vector
    from lwa4_drake.robot.lwa4 import joint_limits

    time_constant = 0.02
    scenario = load_scenario("benchmark", ["presets=[limits]",
                                           f"safety.limit_error_time_constant={time_constant}"])
    assert scenario.control.nonlinear_terms == "gravity"  # the plant adds −M⁻¹Cq̇ itself
    rig = make_filter_rig(scenario)
    block, context, q, M, n = rig.block, rig.context, rig.q, rig.M, rig.plant.num_velocities()
    bias = M @ np.linspace(0.2, -0.4, n)  # C(q, q̇)q̇ on the model port: −δ = M⁻¹Cq̇ moderate
    block.model_port.FixValue(context, model_vector(M, bias, rig.J))
    block.clearance_port.FixValue(context, np.concatenate(([1.0], np.zeros(n + 6))))
    effort = joint_limits(rig.plant).effort
    tau = np.zeros(n)
    # past joint 2's effort (the plant applies the effort), by too little for a row to act
    tau[1] = effort[1] + 0.5 / np.abs(np.linalg.inv(M)[:, 1]).max()
    block.torque_port.FixValue(context, tau)
    command = np.linspace(-0.5, 0.5, n)
    block.acceleration_port.FixValue(context, command)
    block.path_port.FixValue(context, np.zeros(block.path_port.size()))
    qdot = np.full(n, 0.05)
    block.state_port.FixValue(context, np.concatenate([q, qdot]))
    simulator = Simulator(block, context)
    h = scenario.control.period

    def period(k: int) -> np.ndarray:
        """The state [q̇, q̈ commanded, ε̂, started, t] after the block's update at k h."""
        simulator.AdvanceTo((k + 0.5) * h)
        return context.get_discrete_state_vector().value().copy()

    first = period(0)  # the first period: nothing measured yet
    assert block.GetOutputPort("safety_log").Eval(context)[0] == 0  # inactive: τ passes
    assert np.all(first[2 * n:3 * n] == 0.0) and first[3 * n] == 1.0 and first[-1] == 0.0
    np.testing.assert_array_equal(first[:n], qdot)
    commanded = first[n:2 * n]
    clipped = np.minimum(tau, effort)
    np.testing.assert_allclose(commanded, command + np.linalg.solve(M, clipped - tau - bias),
                               rtol=1e-12, atol=1e-9)
    epsilon = np.array([0.3, -0.2, 1.0, 0.0, -1.5, 0.7, 0.1])
    block.state_port.FixValue(context, np.concatenate([q, qdot + (commanded + epsilon) * h]))
    np.testing.assert_allclose(period(1)[2 * n:3 * n], h / time_constant * epsilon, atol=1e-9)
