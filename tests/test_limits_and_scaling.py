"""The arm's limits as filter rows and the scaled path: each row held to its
definition by finite differences, the scaled reference to p(s(t)), and the closed loop:
a path that stops, backs off and resumes for a person, within the URDF's limits."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    TrajectorySource,
)

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.control.path_scaling import (
    PATH_STATE_SIZE,
    PathScaling,
    ScaledPath,
    advance,
    homeward,
)
from lwa4_drake.control.safety.limits import (
    joint_position_rows,
    joint_speed_rows,
    path_rows,
)
from lwa4_drake.control.trajectory import trapezoidal_line
from lwa4_drake.results.limit_metrics import limit_metrics
from lwa4_drake.results.path_metrics import distance_to_segment, settling_time
from lwa4_drake.results.run_folder import run_to_folder
from lwa4_drake.robot.arm import robot
from lwa4_drake.robot.lwa4 import default_joint_limits, joint_limits
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.simulation.simulate import simulate

RNG = np.random.default_rng(19)
N = 7
NAMES = [f"j{k}" for k in range(1, N + 1)]
PERIOD = 1e-3


def residual(C, d, x):
    """C x − d of each row: the barrier's left side, >= 0 where it holds."""
    return C @ x - d


def derivatives(f, t=0.0, step=1e-4):
    """(f, ḟ, f̈) at t by central differences."""
    values = [f(t + k * step) for k in (-1, 0, 1)]
    return (values[1], (values[2] - values[0]) / (2 * step),
            (values[2] - 2 * values[1] + values[0]) / step**2)


def test_joint_rows_are_their_barriers_by_finite_differences():
    limits = default_joint_limits()
    active = np.arange(N)
    q = RNG.uniform(limits.position_lower, limits.position_upper)
    qdot, acc = RNG.uniform(-0.4, 0.4, N), RNG.uniform(-2, 2, N)
    x = RNG.uniform(-1, 1, N)  # Δ: the plant's q̈ = acc + Δ
    qddot = acc + x
    k_v, k0, k1 = 20.0, 16.0, 8.0
    C, d = np.zeros((4 * N, N)), np.zeros(4 * N)
    exact = np.zeros(N)  # no measured acceleration error (tests/test_acceleration_error.py)
    r = joint_speed_rows(C, d, 0, acc, qdot, active, limits.velocity, k_v, exact)
    assert joint_position_rows(C, d, r, acc, q, qdot, active, limits.position_lower,
                               limits.position_upper, k0, k1, exact) == 4 * N
    rows = residual(C, d, x)
    for j in range(N):
        def q_of(t, j=j):
            return q[j] + qdot[j] * t + 0.5 * qddot[j] * t * t
        v, v_dot, _ = derivatives(lambda t, j=j: qdot[j] + qddot[j] * t)
        speed = [limits.velocity[j] - v, limits.velocity[j] + v]  # v_max ∓ q̇ >= 0
        speed_rate = [-v_dot, v_dot]
        for k in range(2):
            assert rows[2 * j + k] == pytest.approx(speed_rate[k] + k_v * speed[k], abs=1e-6)
        for k, h in enumerate((lambda t, j=j: limits.position_upper[j] - q_of(t),
                               lambda t, j=j: q_of(t) - limits.position_lower[j])):
            value, rate, curvature = derivatives(h)
            assert rows[2 * N + 2 * j + k] == pytest.approx(curvature + k1 * rate + k0 * value,
                                                            abs=1e-4)


@pytest.mark.parametrize("may_reverse", [True, False])
def test_path_rows_are_the_start_barrier_and_brake_only(may_reverse):
    s, s_dot, nominal, k0, k1 = 0.2, 0.001, 0.3, 16.0, 8.0
    C, d = np.zeros((2, 1)), np.zeros(2)
    path_rows(C, d, 0, 0, s, s_dot, nominal, k0, k1, may_reverse, PERIOD)
    grid = np.linspace(-5.0, 2.0, 7001)
    holds, physical = [], []
    for delta_s in grid:
        s_ddot = nominal + delta_s
        value, rate, curvature = derivatives(lambda t: s + s_dot * t + 0.5 * s_ddot * t * t)
        start_barrier = curvature + k1 * rate + k0 * value >= 0.0
        forward = s_dot + s_ddot * PERIOD >= 0.0  # no reverse within the tick
        physical.append(start_barrier and (may_reverse or forward) and delta_s <= 0.0)
        holds.append(bool((residual(C, d, np.array([delta_s])) >= 0.0).all()))
    holds, physical = np.array(holds), np.array(physical)
    assert holds.any() and not holds.all()
    disagree = grid[holds != physical]  # only at the interval's ends, to the differences' error
    assert all(min(abs(x - grid[physical].min()), abs(x - grid[physical].max())) < 1e-3
               for x in disagree)
    lowest = grid[holds].min()  # the stop within a tick binds first unless reversing is allowed
    assert lowest == pytest.approx(-k1 * s_dot - k0 * s - nominal if may_reverse
                                   else -s_dot / PERIOD - nominal, abs=2e-3)


class Echo(LeafSystem):
    """Feeds the path block its own nominal s̈ back: the filter that never acts, or (with
    `nudge`) one that changes s̈ by that much on the first tick only, after which the
    block's state feedback runs the schedule on its own."""

    def __init__(self, nudge: float = 0.0):
        super().__init__()
        port = self.DeclareVectorInputPort("path_state", PATH_STATE_SIZE)
        self.DeclareVectorOutputPort("s_ddot", 1, lambda c, out: out.SetFromVector(
            [port.Eval(c)[2] + (nudge if c.get_time() == 0.0 else 0.0)]))


def run_path(path: ScaledPath, duration: float, source):
    builder = DiagramBuilder()
    polynomial = trapezoidal_line(path.start, path.displacement, path.peak_speed,
                                  path.acceleration, path.start_time, path.return_after)
    block = builder.AddSystem(PathScaling(path, PERIOD))
    feed = builder.AddSystem(source)
    if isinstance(source, Echo):
        builder.Connect(block.GetOutputPort("path_state"), feed.get_input_port())
    builder.Connect(feed.get_output_port(), block.acceleration_port)
    reference = builder.AddSystem(TrajectorySource(polynomial, output_derivative_order=2))
    logs = [LogVectorOutput(port, builder, PERIOD) for port in (
        block.GetOutputPort("desired_motion"), block.GetOutputPort("path_state"),
        reference.get_output_port())]
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    context = simulator.get_context()
    return [log.FindLog(context).data().T for log in logs]


PATH = ScaledPath(np.array([0.4, 0.1, 0.5]), np.array([-0.3, 0.1, -0.2]), 0.2, 0.5, 0.3, 1.0)


def test_a_path_the_filter_never_changes_is_the_trapezoid_bit_for_bit():
    motion, _, reference = run_path(PATH, 6.0, Echo())
    assert np.array_equal(motion, reference)


def test_the_scaled_reference_is_p_of_s_and_its_derivatives():
    s_ddot = 0.2  # a constant path acceleration, from the first tick: scaled at once
    motion, state, _ = run_path(PATH, 1.5, ConstantVectorSource([s_ddot]))
    t = np.arange(len(state)) * PERIOD
    s, s_dot, nominal = state[:, 0], state[:, 1], state[:, 2]
    assert s == pytest.approx(0.5 * s_ddot * t * t, abs=1e-12)  # exact for constant s̈
    assert s_dot == pytest.approx(s_ddot * t, abs=1e-12)
    u = PATH.direction
    for k in range(len(t)):
        assert motion[k, :3] == pytest.approx(PATH.point(s[k]), abs=1e-12)
        assert motion[k, 3:6] == pytest.approx(u * s_dot[k], abs=1e-12)
        assert motion[k, 6:] == pytest.approx(u * nominal[k], abs=1e-12)
    x_d = motion[:, :3]  # and x_d's finite differences are the velocity it reports
    assert (x_d[2:] - x_d[:-2]) / (2 * PERIOD) == pytest.approx(motion[1:-1, 3:6], abs=1e-9)


def test_the_nominal_schedule_stops_at_the_end_waits_and_comes_back():
    path = ScaledPath(np.zeros(3), np.array([0.2, 0.0, 0.0]), 0.1, 0.3, 0.0, 0.5)
    _, state, _ = run_path(path, 8.0, Echo(nudge=1e-9))
    s, s_dot = state[:, 0], state[:, 1]
    t = np.arange(len(s)) * PERIOD
    assert s.max() == pytest.approx(path.end, abs=1e-9) and s[-1] == pytest.approx(path.end)
    assert np.all(np.abs(s_dot) <= path.peak_speed + 1e-9)
    at_far_end = np.flatnonzero(np.abs(s - path.length) < 1e-9)
    assert t[at_far_end[-1]] - t[at_far_end[0]] >= path.return_after - 2 * PERIOD  # it waited


def test_limit_metrics_hold_the_tolerances():
    limits = default_joint_limits()
    series = type("Series", (), {})()
    series.t = np.arange(3) * 1e-3
    series.q = np.zeros((3, N))
    series.qdot = np.zeros((3, N))
    series.torque = np.zeros((3, N))
    assert limit_metrics(series, limits, NAMES)["within_limits"]
    series.qdot[1, 1] = 1.009 * limits.velocity[1]
    assert limit_metrics(series, limits, NAMES)["within_limits"]
    series.qdot[1, 1] = 1.011 * limits.velocity[1]
    metrics = limit_metrics(series, limits, NAMES)
    assert not metrics["within_limits"] and metrics["max_joint_speed_ratio"] == pytest.approx(
        1.011)
    series.qdot[1, 1] = 0.0
    series.q[2, 5] = limits.position_upper[5] + 0.011
    metrics = limit_metrics(series, limits, NAMES)
    assert not metrics["within_limits"]
    assert metrics["min_position_limit_margin_rad"] == pytest.approx(-0.011)
    assert metrics["position_limit_margin_by_joint_rad"]["j6"] == pytest.approx(-0.011)


def test_limit_metrics_say_continuous_for_a_joint_without_a_range():
    limits = joint_limits(robot("kinova_gen3").plant)
    series = type("Series", (), {})()
    series.t = np.arange(2) * 1e-3
    series.q = np.full((2, N), 10.0)  # far past 2π on every joint: the ranged ones violate
    series.qdot = np.zeros((2, N))
    series.torque = np.zeros((2, N))
    metrics = limit_metrics(series, limits, NAMES)
    by_joint = metrics["position_limit_margin_by_joint_rad"]
    assert [by_joint[f"j{k}"] for k in (1, 3, 5, 7)] == ["continuous"] * 4
    assert by_joint["j2"] == pytest.approx(2.41 - 10.0)
    assert metrics["min_position_limit_margin_rad"] == pytest.approx(2.23 - 10.0)
    assert not metrics["within_limits"]
    series.q[:] = [10.0, 0.0, -10.0, 0.0, 10.0, 0.0, 100.0]
    assert limit_metrics(series, limits, NAMES)["within_limits"]


def test_path_error_and_arrival_against_hand_geometry():
    start, end = np.zeros(3), np.array([1.0, 0.0, 0.0])
    points = np.array([[0.5, 0.3, 0.0], [-0.4, 0.0, 0.3], [1.3, 0.4, 0.0]])
    assert distance_to_segment(points, start, end) == pytest.approx([0.3, 0.5, 0.5])
    t = np.arange(5.0)
    assert settling_time(t, np.array([5, 0, 3, 0, 0]) * 1e-3, 1e-3) == 3.0
    assert settling_time(t, np.array([5, 0, 3, 0, 2]) * 1e-3, 1e-3) is None


def test_scaling_and_limits_need_the_filter():
    with pytest.raises(ScenarioError, match="trajectory.time_scaling"):
        load_scenario("benchmark", ["trajectory.time_scaling=true"])
    with pytest.raises(ScenarioError, match="safety.joint_limits"):
        load_scenario("benchmark", ["safety.joint_limits=true"])
    with pytest.raises(ScenarioError, match="safety.position_k1"):
        load_scenario("benchmark", ["safety.enabled=true", "safety.joint_limits=true",
                                    "safety.position_k1=30"])
    load_scenario("benchmark", ["safety.enabled=true", "safety.position_k1=30"])  # unused: ok


LIMITS = ["safety.enabled=true", "safety.joint_limits=true", "trajectory.time_scaling=true",
          "safety.k0=25", "safety.k1=10"]


def test_where_no_row_ever_acts_the_limits_and_the_scaling_change_nothing():
    slow = ["duration=1.0", "avoidance.escape_velocity=0", "trajectory.peak_speed=0.02",
            "control.nonlinear_terms=full", "control.null_space=strict", "safety.enabled=true",
            "safety.k0=25", "safety.k1=10"]
    plain = simulate(load_scenario("benchmark", slow))
    limited = simulate(load_scenario("benchmark", [*slow, *LIMITS[1:]]))
    assert (limited.safety[:, 0] == 0).all()  # the rows exist, none acted
    assert np.array_equal(plain.q, limited.q) and np.array_equal(plain.torque, limited.torque)


def test_the_spoon_stops_backs_off_and_resumes_as_the_person_leans_in_and_back(tmp_path):
    # The head leans towards the spoon on its way to the mouth: the head closes on the tool
    # along the path itself, where no self-motion can help; the path must give way.
    scenario = load_scenario("serve_lean", [*LIMITS[1:], "person.motion_start=2.0",
                                            "trajectory.return_after=", "duration=8.0",
                                            "trajectory.allowed_delay=4.0"])
    metrics = run_to_folder(scenario, tmp_path / "run", replay=False, figures=False)
    assert metrics["status"] == "ok"
    assert metrics["max_back_off_m"] > 0.02 and metrics["min_path_speed_ratio"] < 0.0
    assert metrics["min_clearance_margin_m"] >= -1e-3
    assert metrics["within_limits"], metrics["max_joint_speed_ratio"]
    assert metrics["max_path_error_m"] < 1e-3
    assert metrics["completed"] and metrics["delay_s"] > 0.5  # it resumed, late


def test_a_path_through_an_obstacle_is_blocked_and_a_free_one_is_not():
    from lwa4_drake.simulation.posture_search import PostureSearch
    from lwa4_drake.studies.path_feasibility import path_feasibility

    free = load_scenario("benchmark", ["avoidance.links=[1, 2, 3, 4]"])
    assert not path_feasibility(free, points=5, restarts=2).blocked
    search = PostureSearch(free)
    q0 = free.q0
    tip0 = search.chain(q0, np.zeros(N)).tip
    q = search.posture(tip0 + np.array([-0.1, 0.0, 0.0]), q0)  # found: a checked posture
    assert q is not None and np.all(q >= search.lower) and np.all(q <= search.upper)
    # a sphere around the middle of the path: the tool's capsule must pass through it
    middle = tip0 + np.array([-0.3, 0.0, 0.0])
    blocked = load_scenario("benchmark", [
        f"obstacles=[{{name: ob, position: [{middle[0]}, {middle[1]}, {middle[2]}], "
        "radius: 0.02}]"])
    verdict = path_feasibility(blocked, points=9, restarts=2)
    assert verdict.blocked and 0.2 <= verdict.first_blocked_s <= 0.4


def test_at_the_far_end_the_path_may_still_back_off_until_it_heads_back():
    path = ScaledPath(np.zeros(3), np.array([0.3, 0.0, 0.0]), 0.1, 0.3, 0.0, 2.0)
    u = path.direction
    assert np.array_equal(path.tangent(0.1, 1.0, 5.0), u)
    assert np.array_equal(path.tangent(path.length, 4.0, 5.0), u)  # waiting: back off along −u
    assert np.array_equal(path.tangent(path.length, 5.0, 5.0), -u)  # the way back has begun
    assert np.array_equal(path.tangent(0.4, 6.0, 5.0), -u)
    assert path.point(0.4) == pytest.approx([0.2, 0.0, 0.0])


@pytest.mark.parametrize("mode", [0.0, 1.0])
def test_the_bite_taken_turns_the_path_home_from_where_it_gave_way(mode):
    """homeward: the same point, velocity and acceleration on the way back (s → 2L − s,
    ṡ → −ṡ, s̈ → −s̈), returning now; from there the path never heads for the face again."""
    path = ScaledPath(np.zeros(3), np.array([0.3, 0.0, 0.0]), 0.1, 0.3, 0.0, 5.0)
    t = path.nominal_arrival + 1.0  # waiting at the far end, on schedule or backed off
    state = np.array([0.0, 0.0, 0.0, path.nominal_return]) if mode == 0.0 else \
        np.array([0.22, -0.04, 1.0, path.nominal_return])  # (mode 0: at the far end)
    s, s_dot = path.scheduled(t) if mode == 0.0 else state[:2]
    turned, s_ddot = homeward(path, state, 0.05, t)
    assert turned[3] == t and turned[2] == 1.0 and s_ddot == (0.05 if s >= path.length
                                                              else -0.05)
    assert path.point(turned[0]) == pytest.approx(path.point(s), abs=1e-15)
    velocity = path.tangent(s, t - 1e-9, path.nominal_return) * s_dot
    assert path.tangent(turned[0], t, turned[3]) * turned[1] == pytest.approx(velocity)
    again, s_ddot_again = homeward(path, turned, s_ddot, t + PERIOD)
    assert np.array_equal(again, turned) and s_ddot_again == s_ddot  # on its way: unchanged
    # on schedule once the schedule's way back has begun: left on schedule
    late = path.nominal_return + 0.5
    on_schedule = np.array([0.0, 0.0, 0.0, path.nominal_return])
    assert np.array_equal(homeward(path, on_schedule, 0.05, late)[0], on_schedule)
    # a filter that backs it off hard, towards the face: it stops at the far end, no further
    state = turned
    for k in range(2000):
        state = advance(path, state, -1.0, -1.0, t + k * PERIOD, PERIOD)
        assert state[0] >= path.length and path.goal(state[0], t + k * PERIOD,
                                                     state[3]) == path.end


def test_the_speed_rows_aim_at_the_speed_target():
    """Scene 0 of the static campaign's seed 0 drives a joint to its speed row: the fastest
    joint then runs at safety.speed_target of its URDF speed, 0.98 by default and 0.85 when
    asked."""
    from lwa4_drake.simulation.scenario import scenario_from_document
    from lwa4_drake.studies.campaign.methods import METHODS
    from lwa4_drake.studies.campaign.scenes import scene_document

    limits = default_joint_limits()
    for target in (0.98, 0.85):
        scenario = scenario_from_document(
            scene_document(0, 0), "scene", [*METHODS["exp_vm20+safety+limits"],
                                            f"safety.speed_target={target}"])
        series = simulate(scenario)
        assert series.status == "ok", series.message
        ratio = (np.abs(series.qdot) / limits.velocity).max()
        assert ratio == pytest.approx(target, abs=0.005)
