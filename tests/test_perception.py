"""The scene as perceived: the tracker against a point of known motion and its
analytic error bound, that the control never reads the truth, the protective stop of a stale
view, and the perception section's checks."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.geometry.critical_points import MOTION_SIZE
from lwa4_drake.perception.observer import STALE, ObservedScene, SensorSettings
from lwa4_drake.perception.tracker import TrackerDesign
from lwa4_drake.results.figures import perception_figure
from lwa4_drake.results.metrics import compute_metrics
from lwa4_drake.robot.lwa4 import default_joint_limits
from lwa4_drake.simulation.diagram import build_diagram
from lwa4_drake.simulation.scenario import load_scenario, scenario_from_document
from lwa4_drake.simulation.simulate import simulate

AMPLITUDE, OMEGA = 0.05, 2 * np.pi * 0.8  # a sway of ±5 cm at 0.8 Hz: 1.26 m/s² at most


class SwayingPoint(LeafSystem):
    """One sphere's motion row, x = A sin ωt, exact velocity and acceleration."""

    def __init__(self) -> None:
        super().__init__()

        def calc(context, out):
            t = context.get_time()
            p, v, a = (np.array([AMPLITUDE * f, 0.0, 0.0]) for f in (
                np.sin(OMEGA * t), OMEGA * np.cos(OMEGA * t), -OMEGA ** 2 * np.sin(OMEGA * t)))
            out.SetFromVector(np.concatenate([p, p, v, v, a, a]))

        self.DeclareVectorOutputPort("true_motion", MOTION_SIZE, calc)


def _observe(noise: float, rate: float = 30.0, latency: float = 0.05, duration: float = 4.0):
    """(observer, t, the x estimate's error, horizon τ) of a swaying point, logged at 1 kHz."""
    builder = DiagramBuilder()
    truth = builder.AddSystem(SwayingPoint())
    sensor = SensorSettings(rate, latency, noise, 0.0, 0.2, 3.0, 3.0, seed=4)
    observer = builder.AddSystem(ObservedScene(sensor, np.array([False]), np.array([0]), 1e-3))
    builder.Connect(truth.get_output_port(), observer.true_motion_port)
    estimate = LogVectorOutput(observer.GetOutputPort("estimated_motion"), builder, 1e-3)
    log = LogVectorOutput(observer.GetOutputPort("perception_log"), builder, 1e-3)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(duration)
    context = simulator.get_context()
    t = estimate.FindLog(context).sample_times()
    x = estimate.FindLog(context).data()[0]
    return observer, t, x - AMPLITUDE * np.sin(OMEGA * t), log.FindLog(context).data()[2]


@pytest.mark.parametrize("rate, latency", [(30.0, 0.05), (15.0, 0.15)])
def test_without_noise_the_prediction_stays_within_the_acceleration_bound(rate, latency):
    observer, t, error, tau = _observe(0.0, rate, latency)
    settled = t > 1.0
    bound = np.array([observer.tracker.lag_bound(h, AMPLITUDE * OMEGA ** 2)
                      for h in tau[settled]])
    assert (np.abs(error[settled]) <= bound).all()
    assert np.abs(error[settled]).max() > 0.3 * bound.max()  # the bound is not loose by 3×
    assert tau[settled].min() >= latency and tau[settled].max() <= latency + 1 / rate + 2e-3


def test_with_noise_the_margin_covers_the_error_at_its_confidence():
    observer, t, error, tau = _observe(0.003, duration=20.0)
    settled = t > 1.0
    margin = np.array([observer.tracker.margin(h, 3.0, AMPLITUDE * OMEGA ** 2)
                       for h in tau[settled]])
    assert np.mean(np.abs(error[settled]) <= margin) >= 0.997
    assert np.abs(error[settled]).max() > 3e-3  # the noise is there


def test_the_noise_covariance_is_the_filters_own():
    """P_n against Monte Carlo: a point at rest, many seeds of noise, the α-β recursion."""
    design = TrackerDesign.design(1 / 30, 0.003, 3.0)
    rng = np.random.default_rng(0)
    position, velocity = rng.normal(0.0, 0.003, 20000), np.zeros(20000)
    for _ in range(200):
        position, velocity = design.correct(position, velocity, design.period,
                                            rng.normal(0.0, 0.003, position.size))
    tau = 0.066
    assert np.std(position + velocity * tau) == pytest.approx(design.noise_sigma(tau), rel=0.03)


def _perceived_sphere_scene():
    return scenario_from_document(
        {"obstacles": [{"name": "ob1", "position": [0.3, 0.2, 0.6], "radius": 0.05}]},
        "perceived", ["safety.enabled=true", "safety.joint_limits=true",
                      "trajectory.time_scaling=true", "perception.enabled=true"])


def test_a_point_known_at_rest_is_the_mean_of_its_frames():
    """An obstacle known static: its velocity is exactly zero, its error after k frames has
    σ/√k (a Monte Carlo over 10 obstacles' 6 coordinates and 5 seeds), and its margin is
    z σ/√k, at any horizon."""
    noise, frames, m = 0.003, 30, 10
    truth = np.random.default_rng(0).uniform(-0.5, 0.5, (m, 6))
    rows = np.zeros((m, MOTION_SIZE))
    rows[:, :6] = truth
    errors = []
    for seed in range(5):
        builder = DiagramBuilder()
        source = builder.AddSystem(ConstantVectorSource(rows.ravel()))
        sensor = SensorSettings(30.0, 0.05, noise, 0.0, 0.2, 3.0, 3.0, seed=seed)
        observer = builder.AddSystem(ObservedScene(sensor, np.ones(m, dtype=bool),
                                                   np.arange(m), 1e-3))
        builder.Connect(source.get_output_port(), observer.true_motion_port)
        simulator = Simulator(builder.Build())
        simulator.AdvanceTo(0.05 + (frames - 1) / 30.0 + 0.01)  # the 30th frame has arrived
        context = observer.GetMyContextFromRoot(simulator.get_context())
        estimate = observer.GetOutputPort("estimated_motion").Eval(context).reshape(m, -1)
        assert (estimate[:, 6:] == 0.0).all()  # no velocity, no acceleration
        margin = observer.GetOutputPort("pair_margin").Eval(context)
        np.testing.assert_allclose(margin, 3.0 * noise / np.sqrt(frames), rtol=1e-12)
        errors.append((estimate[:, :6] - truth).ravel())
    spread = np.std(np.concatenate(errors)) * np.sqrt(frames) / noise
    assert 0.85 < spread < 1.15, spread


def test_the_control_never_reads_the_truth():
    """The camera's truth moved between two frames: nothing the control outputs changes until
    the next frame has arrived, and then it does. (The control's objective asks SceneGraph for
    nothing: its table is perceived.)"""
    runs = []
    for moved in (False, True):
        diagram, handles = build_diagram(_perceived_sphere_scene())
        simulator = Simulator(diagram)
        root = simulator.get_mutable_context()
        handles.plant.SetPositions(handles.plant.GetMyContextFromRoot(root), handles.q0)
        simulator.AdvanceTo(0.48)  # frames at k/30 s: the last at 0.467 s, the next at 0.5 s
        if moved:  # the sphere 5 cm along x, as the camera will see it
            truth = diagram.GetSubsystemByName("static_obstacles")
            source = truth.get_mutable_source_value(truth.GetMyMutableContextFromRoot(root))
            source.set_value(source.value() + np.r_[0.05, 0, 0, 0.05, 0, 0, np.zeros(12)])
        torque = handles.safety.GetOutputPort("torque")
        context = handles.safety.GetMyContextFromRoot(root)
        at = [torque.Eval(context).copy()]
        simulator.AdvanceTo(0.549)  # the frame of 0.5 s arrives at 0.55 s
        at.append(torque.Eval(context).copy())
        simulator.AdvanceTo(0.56)
        at.append(torque.Eval(context).copy())
        runs.append(at)
        assert not handles.objective.table.geometry["from_drake"].any()
    (now, before_arrival, after), (now_moved, before_moved, after_moved) = runs
    assert np.array_equal(now, now_moved) and np.array_equal(before_arrival, before_moved)
    assert not np.array_equal(after, after_moved)


def test_an_outage_stops_the_arm_before_the_clearance_and_it_resumes(tmp_path):
    """Half a second without frames while the spoon comes (a still person): a protective stop
    along the path within the limits, the true clearance kept, and the serving resumed."""
    scenario = load_scenario("serve_still")
    scenario.duration, scenario.trajectory.allowed_delay = 6.0, 2.0
    scenario.perception.enabled = True
    scenario.perception.outage = [2.0, 2.5]
    series = simulate(scenario)
    assert series.status == "ok"
    stale = series.perception[:, STALE] > 0.5
    outage = stale & (series.t > 1.0)
    assert outage.any() and series.t[outage].min() == pytest.approx(2.0 + 0.2, abs=0.04)
    speed = series.path[:, 1]
    assert speed[outage].min() == 0.0  # at a standstill within the outage
    assert speed[series.t > 2.0 + 0.2].max() > 0.05  # and on its way again after it
    limits = default_joint_limits()
    assert (np.abs(series.qdot) <= limits.velocity * 1.001).all()
    assert (series.capsule_distances - series.pair_clearances).min() > -1e-3
    report = compute_metrics(series, scenario, limits)["perception"]
    (stop,) = report["protective_stops"]  # from 0.2 s after the last frame to the next one's
    assert stop["start_s"] == pytest.approx(series.t[outage].min())  # arrival (2.5 s + 0.05)
    assert stop["duration_s"] == pytest.approx(2.5 + 1 / 30 + 0.05 - (2.0 + 0.2), abs=0.04)
    figure = perception_figure(series, tmp_path / "perception.png", 0.15)
    assert figure.read_bytes()[:4] == b"\x89PNG"
    assert report["frames_lost"] == sum(2.0 <= k / 30 <= 2.5 for k in range(200)) and report["margin_covered_fraction"] > 0.99


@pytest.mark.parametrize("overrides, message", [
    (["perception.rate=0"], "perception.rate: must be > 0"),
    (["perception.rate=5000"], "perception.rate: must be <= the control rate"),
    (["perception.dropout=1"], "perception.dropout: must be within [0, 1)"),
    (["perception.outage=[3, 1]"], "perception.outage: must be [start, end]"),
    (["perception.stale_after=0.01"], "perception.stale_after: must be longer than a frame"),
    (["perception.noise=-0.001"], "perception.noise: must be >= 0"),
    (["perception.enabled=true"], "perception.enabled: the filter's clearances"),
    (["perception.enabled=true", "safety.enabled=true"],
     "perception.enabled: a stale view stops the arm"),
])
def test_the_perception_section_is_checked(overrides, message):
    with pytest.raises(ScenarioError, match=None) as error:
        scenario_from_document({}, "bad", overrides)
    assert message in str(error.value) and "\n" not in str(error.value)
