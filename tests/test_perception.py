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
from lwa4_drake.perception.camera import Camera, SensorSettings
from lwa4_drake.perception.observer import STALE, ObservedScene
from lwa4_drake.perception.tracker import TrackerDesign, alpha_beta_correct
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


def _tracked(builder: DiagramBuilder, sensor: SensorSettings, truth, static: np.ndarray,
             pair_obstacle: np.ndarray) -> ObservedScene:
    """A camera on `truth` (an output port) and the tracker of its frames, at 1 kHz."""
    camera = builder.AddSystem(Camera(sensor, static.size, 1e-3))
    observer = builder.AddSystem(ObservedScene(sensor, static, pair_obstacle, 1e-3))
    builder.Connect(truth, camera.true_motion_port)
    builder.Connect(camera.get_output_port(), observer.frames_port)
    return observer


def _observe(noise: float, rate: float = 30.0, latency: float = 0.05, duration: float = 4.0):
    """(observer, t, the x estimate's error, horizon τ) of a swaying point, logged at 1 kHz."""
    builder = DiagramBuilder()
    truth = builder.AddSystem(SwayingPoint())
    sensor = SensorSettings(rate, latency, noise, 0.0, 0.2, 3.0, 3.0, seed=4)
    observer = _tracked(builder, sensor, truth.get_output_port(), np.array([False]),
                        np.array([0]))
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
        observer = _tracked(builder, sensor, source.get_output_port(), np.ones(m, dtype=bool),
                            np.arange(m))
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
    # at a standstill within the outage (to rounding: the filter's path rows may act there)
    assert abs(speed[outage]).min() <= 1e-12 and speed[outage].min() >= -1e-12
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


def test_the_everyday_part_bounds_cover_every_everyday_motion_and_are_not_loose():
    """person/motion_bounds.py's table against the envelope it claims: every part's ends, in
    every everyday motion of every percentile, accelerate at most by its bound, and the bound
    is within its 5 % headroom and 0.05 m/s² of rounding of the larger side's envelope."""
    from lwa4_drake.person.motion_bounds import EVERYDAY_ACCELERATION_M_S2, everyday_envelope

    envelope = everyday_envelope()
    for part, bound in EVERYDAY_ACCELERATION_M_S2.items():
        mirror = part.replace("left", "right") if "left" in part else part.replace("right",
                                                                                   "left")
        sides = max(envelope[part], envelope[mirror])
        assert envelope[part] <= bound <= 1.05 * sides + 0.05, (part, envelope[part], bound)
    assert EVERYDAY_ACCELERATION_M_S2["head"] < 0.5 * EVERYDAY_ACCELERATION_M_S2["hand_right"]


@pytest.mark.parametrize("rate, latency", [(30.0, 0.05), (90.0, 0.02)])
def test_each_parts_margin_bounds_its_tracking_error_in_every_everyday_motion(rate, latency):
    """The α-β tracker on every part's segment ends through each everyday motion (no noise):
    at every 1 ms tick the prediction's error stays within the lag bound of the part's own
    acceleration bound at that tick's horizon τ (perception/tracker.py's bound, the table of
    person/motion_bounds.py), for the 50th and 95th percentile."""
    from lwa4_drake.person.anthropometry import dimensions
    from lwa4_drake.person.body import PART_NAMES, SeatedBody
    from lwa4_drake.person.motion_bounds import EVERYDAY_ACCELERATION_M_S2
    from lwa4_drake.person.motions import MEAL_KINDS, SCRIPTED, _scripted

    from lwa4_drake.perception.observer import MIN_DESIGN_ACCELERATION

    bound = np.repeat([EVERYDAY_ACCELERATION_M_S2[n] for n in PART_NAMES], 2)  # (24,) ends
    # each part's tracker is the Kalman filter of its own bound, as the observer's
    values, which = np.unique(bound, return_inverse=True)
    designs = [TrackerDesign.design(1.0 / rate, 0.003, max(a, MIN_DESIGN_ACCELERATION))
               for a in values]
    alpha = np.array([designs[i].alpha for i in which])[:, None]
    beta_rate = np.array([designs[i].beta / designs[i].period for i in which])[:, None]

    def lag(tau: float) -> np.ndarray:  # each end's lag bound per m/s² at the horizon τ
        return np.array([design.lag_per_acceleration(tau) for design in designs])[which]
    worst = 0.0
    for percentile in ("p50", "p95"):
        body = SeatedBody(dimensions(percentile), np.zeros(3), 0.0)

        def ends(motion, t):
            rows = [body.segments(*(x[0] for x in motion.sample(np.array([ti]))))
                    for ti in t]
            return np.array([r[:, :6].reshape(-1, 3) for r in rows])  # (len(t), 24, 3)

        for kind in MEAL_KINDS:
            motion = _scripted(0.2, SCRIPTED[kind])
            frames = np.arange(0.0, motion.end_time + 0.5, 1.0 / rate)
            seen = ends(motion, frames)
            position, velocity = seen[0].copy(), np.zeros_like(seen[0])
            tracks = [(position.copy(), velocity.copy())]
            for k in range(1, frames.size):
                position, velocity = alpha_beta_correct(position, velocity, 1.0 / rate, seen[k],
                                                        alpha, beta_rate)
                tracks.append((position.copy(), velocity.copy()))
            ticks = np.arange(latency, frames[-1], 1e-3)
            truth = ends(motion, ticks)
            for t, true in zip(ticks, truth, strict=True):
                k = int(np.floor((t - latency) * rate + 1e-9))
                tau = t - frames[k]
                estimate = tracks[k][0] + tracks[k][1] * tau
                error = np.linalg.norm(estimate - true, axis=1)
                allowed = bound * lag(tau)
                assert (error <= allowed + 1e-12).all(), (kind, t, np.max(error - allowed))
                worst = max(worst, float(np.max(error / np.maximum(allowed, 1e-12),
                                                where=allowed > 0, initial=0.0)))
    assert worst > 0.2  # the bound is not loose by 5×


def test_with_the_camera_the_arm_keeps_the_approach_rules_on_the_truth():
    """serve_still seen at the default camera (30 Hz, 50 ms late, 3 mm): judged on the true
    person, the arm never moves towards a part inside its clearance nor towards one within the
    activation distance faster than its region allows (the contact speed rows bound the
    speed at the least true distance, over every normal the true geometry may have; with the
    rows on the seen geometry alone this scene broke them in 109 samples)."""
    scenario = load_scenario("serve_still", ["perception.enabled=true", "duration=7.0",
                                             "trajectory.allowed_delay=0"])
    series = simulate(scenario)
    assert series.status == "ok"
    monitor = compute_metrics(series, scenario, default_joint_limits())["person"][
        "contact_monitor"]
    assert monitor["samples_within_activation"] > 1000  # the spoon came near the face
    assert monitor["robot_approach_violations"] == 0
    assert monitor["clearance_rule_violations"] == 0 and monitor["contacts"] == 0


def test_the_face_camera_gives_the_heads_tracks_and_margins_and_the_body_camera_the_rest():
    """perception.face: a second ObservedScene at 90 Hz, 20 ms watches the head, and the view
    takes the head's rows and pairs from it (the tool-face pair's margin is the face camera's
    own bound), every other obstacle's from the body camera; it is stale when either is."""
    from lwa4_drake.perception.fused_view import FusedView
    from lwa4_drake.person.motion_bounds import EVERYDAY_ACCELERATION_M_S2

    view = FusedView(np.array([False, True]), np.array([0, 1, 1, 0]))
    context = view.CreateDefaultContext()
    for camera, value in (("body", 1.0), ("face", 2.0)):
        view.GetInputPort(f"{camera}_motion").FixValue(context, np.full(2 * MOTION_SIZE, value))
        view.GetInputPort(f"{camera}_margin").FixValue(context, np.full(4, value))
        view.GetInputPort(f"{camera}_stale").FixValue(context, [value == 2.0])
    view.GetInputPort("body_log").FixValue(context, np.arange(6.0))
    rows = view.GetOutputPort("estimated_motion").Eval(context).reshape(2, MOTION_SIZE)
    assert (rows[0] == 1.0).all() and (rows[1] == 2.0).all()
    np.testing.assert_array_equal(view.GetOutputPort("pair_margin").Eval(context), [1, 2, 2, 1])
    assert view.GetOutputPort("stale").Eval(context)[0] == 1.0

    scenario = load_scenario("serve_still", ["perception.enabled=true",
                                             "perception.face.enabled=true"])
    diagram, handles = build_diagram(scenario)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.5)
    margin = handles.observer.GetOutputPort("pair_margin").Eval(
        handles.observer.GetMyContextFromRoot(simulator.get_context()))
    keys = handles.pair_table.keys
    bound = EVERYDAY_ACCELERATION_M_S2["face"]
    face_design = TrackerDesign.design(1 / 90, 0.003, bound)  # the face's own tracker
    assert margin[keys.index("link4/face")] == pytest.approx(  # at its frame-held horizon
        face_design.margin(0.02 + 1 / 90, 3.0, bound), rel=1e-12)
    assert margin[keys.index("link4/face")] < 0.5 * margin[keys.index("link4/neck")]


def test_fresh_draws_of_the_random_motion_stay_within_its_part_bounds():
    """person/motion_bounds.py's random table came from 200 draws (seeds 1000-1199): 30 other
    draws, every percentile, at the adversarial family's fastest 1.6 m/s, stay within it, and
    the hands' bound is past what one bound of 3 m/s² for every part assumed."""
    from lwa4_drake.person.motion_bounds import RANDOM_ACCELERATION_M_S2, random_envelope

    envelope = random_envelope(range(30))
    for part, bound in RANDOM_ACCELERATION_M_S2.items():
        assert envelope[part] <= bound, (part, envelope[part], bound)
    assert max(envelope["hand_left"], envelope["hand_right"]) > 3.0
