"""Power and force limiting in the safety filter (control/safety/contact_speed.py) and on a
logged run (person/contact_monitor.py): the robot's effective mass against the plant's own
impulse response at a link's critical point, the filter's row against v_max worked out by
hand from ISO/TS 15066 Table A.2, the spoon's slow approach, and the causes of contacts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.analysis import Simulator

from lwa4_drake.control.path_scaling import ScaledPath, SpeedCap
from lwa4_drake.control.safety.contact_speed import (
    CLEARANCE_SLOPE,
    CONTACT_SPEED_TARGET,
    LEAD_DISTANCE_M,
    LEAD_SLOPE,
    contact_speed_rows,
    permissible_contact_speed,
    robot_effective_mass,
)
from lwa4_drake.person.body import PART_NAMES
from lwa4_drake.person.contact_limits import permissible_speed, region_of, region_row
from lwa4_drake.person.contact_monitor import (
    AVOIDABLE,
    ROBOT_CAUSED,
    UNAVOIDABLE,
    ArmAtSample,
    ContactRules,
    approach_speeds,
    monitor_contacts,
)
from lwa4_drake.geometry.critical_points_kernels import critical_points
from lwa4_drake.robot.arm import robot
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.robot.lwa4 import PAPER_LINK_BODY, arm_plant

LWA4 = robot("lwa4")

Q = np.array([0.3, 0.6, -0.4, 1.1, 0.2, -0.5, 0.4])


def _link_point(arm: ArmAtSample, link: int, along: float = 0.5) -> np.ndarray:
    """A point on paper link `link`'s axis (between its body's origin and the next's)."""
    origins = arm.chain(Q, np.zeros(7)).origins
    body = PAPER_LINK_BODY[link]
    end = origins[body] if body < 7 else arm.chain(Q, np.zeros(7)).tip
    return origins[body - 1] + along * (end - origins[body - 1])


@pytest.mark.parametrize("link", [2, 3, 4])
def test_the_effective_mass_is_the_plants_impulse_response_at_a_critical_point(link):
    """An impulse P along n̂ at a point of a link changes the point's speed along n̂ by
    P / m_R: the plant, simulated through a 1 ms push, against the filter's m_R."""
    arm = ArmAtSample(LWA4)
    point = _link_point(arm, link)
    n = np.array([0.3, -0.8, 0.5]) / np.linalg.norm([0.3, -0.8, 0.5])
    J = arm.point_jacobian(Q, f"link{link}", point)
    plant = arm_plant()
    body = plant.GetBodyByName(f"arm_{PAPER_LINK_BODY[link]}_link")

    def speed_change(force: float) -> float:
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, Q)
        X_WB = plant.EvalBodyPoseInWorld(context, body)
        applied = ExternallyAppliedSpatialForce()
        applied.body_index, applied.p_BoBq_B = body.index(), X_WB.inverse() @ point
        applied.F_Bq_W = SpatialForce(np.zeros(3), force * n)
        plant.get_applied_spatial_force_input_port().FixValue(context, [applied])
        plant.get_actuation_input_port().FixValue(context, np.zeros(7))
        simulator = Simulator(plant, context)
        simulator.get_mutable_integrator().set_target_accuracy(1e-10)
        simulator.AdvanceTo(1e-3)
        return float(n @ J @ context.get_continuous_state().get_generalized_velocity()
                     .CopyToVector())

    impulse = 50.0 * 1e-3  # 50 N for 1 ms
    response = (speed_change(50.0) - speed_change(0.0)) / impulse  # gravity cancels
    plant_context = plant.CreateDefaultContext()
    plant.SetPositions(plant_context, Q)
    M = plant.CalcMassMatrix(plant_context)
    assert robot_effective_mass(np.linalg.cholesky(M), J.T @ n) == pytest.approx(
        1.0 / response, rel=2e-3)


def _region_rows(part: str, distance: float, clearance: float = 0.03, margin: float = 0.0,
                 radii: float = 0.0, across: float = 0.0, slide: tuple = (0.0, 0.0),
                 target: float = CONTACT_SPEED_TARGET):
    """The filter's one contact speed row for a pair of `part` at `distance` (m), held at
    `clearance` of which `margin` is the tracker's, the link point moving at `across` m/s
    across n̂, `slide` (|ω × ê| g, |ω × ê| L) the critical point's sliding terms, aiming at
    `target` of v_max."""
    arm = ArmAtSample(LWA4)
    plant = arm_plant()
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, Q)
    M = plant.CalcMassMatrix(context)
    n = np.array([0.0, 0.6, -0.8])
    jtu = arm.point_jacobian(Q, "link3", _link_point(arm, 3)).T @ n
    qdot, acc, drift, rate = 0.1 * np.ones(7), np.linspace(-1, 1, 7), 0.07, -0.05
    C, d = np.zeros((1, 7)), np.zeros(1)
    touching, no_contact = np.zeros(1, dtype=bool), np.zeros(1, dtype=bool)
    r = contact_speed_rows(C, d, 0, M, acc, qdot, np.arange(7), jtu[None, :], np.array([drift]),
                           np.array([distance]), np.array([rate]), np.array([clearance]),
                           np.array([1.0]), 1e-9, 0.15, 20.0,
                           np.array([region_row(part, True, 0.06)]), touching, no_contact,
                           np.array([margin]), np.array([radii]), np.array([[across, *slide]]),
                           target)
    assert touching[0] == (r == 1 and distance < 0.0)
    assert no_contact[0] == (r == 1 and not region_of(part).contact_permitted)
    return r, C[0], d[0], M, jtu, qdot, acc, drift, rate


@pytest.mark.parametrize("part, force, spring, body_mass, cap", [
    ("head", 65.0, 75e3, 4.4, 0.06),         # the face: no contact allowed, quasi-static F
    ("hand_right", 2 * 140.0, 75e3, 0.6, math.inf)])  # hands: transient, 2F
def test_the_filter_row_bounds_the_speed_towards_a_region_by_its_hand_computed_v_max(
        part, force, spring, body_mass, cap):
    r, C, d, M, jtu, qdot, acc, drift, rate = _region_rows(part, 0.1)
    m_r = 1.0 / (jtu @ np.linalg.solve(M, jtu))
    mu = 1.0 / (1.0 / body_mass + 1.0 / m_r)
    v_max = min(force / math.sqrt(mu * spring), cap)
    assert permissible_speed(region_of(part), m_r, True, 0.06) == pytest.approx(v_max)

    def row_bound(distance):  # the bound and its rate (v and v̇ of contact_speed.py)
        near = CLEARANCE_SLOPE * (distance - 0.03)
        bound, bound_rate = ((near, CLEARANCE_SLOPE * rate) if near < CONTACT_SPEED_TARGET * v_max
                             else (CONTACT_SPEED_TARGET * v_max, 0.0))
        lead = max(distance - 0.15, 0.0)
        return bound + LEAD_SLOPE * lead, bound_rate + (LEAD_SLOPE * rate if lead else 0.0)

    # ḃ + k_v b >= 0 on b = v + (J_cᵀn̂)·q̇: (J_cᵀn̂)·Δ >= −(J_cᵀn̂·q̈ + drift + v̇ + k_v b)
    assert r == 1 and np.allclose(C, jtu)
    for distance in (0.1, 0.03 + 0.5 * CONTACT_SPEED_TARGET * v_max / CLEARANCE_SLOPE,
                     0.15 + 0.02):
        bound, bound_rate = row_bound(distance)
        _, _, d_at, *_ = _region_rows(part, distance)
        assert d_at == pytest.approx(-(jtu @ acc + drift + bound_rate
                                       + 20.0 * (jtu @ qdot + bound)))
    assert row_bound(0.1)[0] == pytest.approx(  # the face at v_max, a hand still slower
        CONTACT_SPEED_TARGET * v_max if part == "head" else CLEARANCE_SLOPE * 0.07)
    # inside d_s nothing towards the part (the bound above is continuous there)
    *_, d_inside = _region_rows(part, 0.02)[:3]
    assert d_inside == pytest.approx(-(jtu @ acc + drift + 20.0 * (jtu @ qdot)))
    assert _region_rows(part, -0.01)[0] == 1  # in contact: a row, marked touching
    assert _region_rows(part, 0.15 + LEAD_DISTANCE_M + 1e-3)[0] == 0  # beyond: no row
    # safety.pfl_speed_target: the real arm's rows aim at 0.9 of v_max (at 0.16 m, where the
    # clearance's ramp allows more for either part, in the lead's first 10 mm)
    assert 0.9 * v_max < CLEARANCE_SLOPE * (0.16 - 0.03)
    _, _, d_real, *_ = _region_rows(part, 0.16, target=0.9)
    bound = 0.9 * v_max + LEAD_SLOPE * (0.16 - 0.15)
    assert d_real == pytest.approx(-(jtu @ acc + drift + LEAD_SLOPE * rate
                                     + 20.0 * (jtu @ qdot + bound)))


def test_the_compiled_formula_is_the_standards_for_every_part():
    for part in PART_NAMES:
        for m_r in (0.5, 3.6, 40.0):
            row = region_row(part, True, 0.06)
            assert permissible_contact_speed(*row, m_r) == pytest.approx(
                permissible_speed(region_of(part), m_r, True, 0.06))


def test_the_spoon_slows_linearly_to_the_approach_speed_and_still_arrives():
    L = 0.5
    path = ScaledPath(np.zeros(3), np.array([L, 0.0, 0.0]), 0.15, 0.3, 0.0, 3.0,
                      SpeedCap.approach(L, 0.15, 0.06, 0.1))
    s, s_dot, t, h, peak_near = 0.0, 0.0, 0.0, 1e-3, 0.0
    while s < L - 1e-9 and t < 20.0:
        s_ddot = path.nominal_acceleration(s, s_dot, t, path.nominal_return, h)
        s, s_dot, t = s + s_dot * h + 0.5 * s_ddot * h * h, s_dot + s_ddot * h, t + h
        ramp = 0.15 + (0.06 - 0.15) * (s - (L - 0.1)) / 0.1
        assert s_dot <= max(min(0.15, ramp), 0.06) + 2e-3 or s < L - 0.1
        if s > L - 0.01:
            peak_near = max(peak_near, s_dot)
    assert s >= L - 1e-6 and peak_near <= 0.06 + 1e-3
    assert path.allowed_speed(L + 0.2) == 0.15  # the way back keeps the peak speed


def _contact_arrays(link: int, normal: np.ndarray, robot_speed: float, part_speed: float):
    """A 1 kHz log of one pair whose distance goes below 0 at t = 0.1 s."""
    arm = ArmAtSample(LWA4)
    t = np.arange(0.0, 0.2, 1e-3)
    point = _link_point(arm, link)
    capsule = (0.1 - t)[:, None] * 0.05
    rate = -(robot_speed + part_speed) * np.ones((t.size, 1))
    return (t, np.tile(Q, (t.size, 1)), capsule, rate, part_speed * np.ones((t.size, 1)),
            np.tile(point, (t.size, 1, 1)), np.tile(normal, (t.size, 1, 1)))


@pytest.mark.parametrize("link, robot_speed, part_speed, cause", [
    (4, 0.05, 0.0, ROBOT_CAUSED),     # the arm moved into a still hand
    (4, 0.0, 0.01, AVOIDABLE),        # the hand crept in more slowly than the arm can leave
    (4, 0.0, 5.0, UNAVOIDABLE),       # faster than any retreat within the speed limits
])
def test_contacts_are_classified_by_who_closed_in(link, robot_speed, part_speed, cause):
    arm = ArmAtSample(LWA4)
    n = np.array([0.6, 0.0, 0.8])
    arrays = _contact_arrays(link, n, robot_speed, part_speed)
    result = monitor_contacts(*arrays, ["link4/hand_right"], np.array([0.03]), np.array([0.04]),
                              ContactRules(True, 0.06, 0.15), LWA4)
    contact = result["contact_list"][0]
    assert result["contacts"] == 1 and contact["cause"] == cause
    assert contact["region"] == "hands and fingers" and contact["force_limit_n"] == 280.0
    jtu = arm.point_jacobian(Q, f"link{link}", arrays[5][0, 0]).T @ n
    assert contact["arm_retreat_speed_m_s"] == pytest.approx(np.abs(jtu) @ arm.speed_limits)
    assert result["robot_approach_violations"] == (robot_speed > 0) * int(
        (arrays[2][:, 0] < 0.03).sum())
    assert result["pass_through_samples"] == 0 and not contact["passed_through"]


def test_a_part_through_the_link_is_not_judged_past_its_own_radius():
    """The contact of _contact_arrays reaches 5 mm deep; a part of 2 mm radius then has its
    axis inside the link: from there on its samples are pass-through, not approach."""
    arrays = _contact_arrays(4, np.array([0.6, 0.0, 0.8]), 0.05, 0.0)
    capsule = arrays[2][:, 0]
    result = monitor_contacts(*arrays, ["link4/hand_right"], np.array([0.03]), np.array([0.002]),
                              ContactRules(True, 0.06, 0.15), LWA4)
    through = int((capsule < -0.002).sum())
    assert through > 0 and result["pass_through_samples"] == through
    assert result["robot_approach_violations"] == int((capsule < 0.03).sum()) - through
    assert result["contact_list"][0]["passed_through"]
    assert result["contact_list"][0]["cause"] == ROBOT_CAUSED  # judged at its start


def test_the_approach_figure_data_hold_the_speed_against_each_regions_limit():
    """Per part, the nearest pair's robot speed; its limit NaN beyond the activation distance,
    0 inside d_s, the standard's v_max (with m_R at that sample) in between."""
    arm = ArmAtSample(LWA4)
    n = np.array([0.6, 0.0, 0.8])
    t, q, _, _, part_rate, points, normals = _contact_arrays(4, n, 0.05, 0.0)
    capsule = np.column_stack([0.2 - t, 0.3 - t])  # link4 nearer than link3
    arrays = (t, q, capsule, np.full_like(capsule, -0.05), np.zeros_like(capsule),
              np.repeat(points, 2, axis=1), np.repeat(normals, 2, axis=1))
    rules = ContactRules(True, 0.06, 0.15)
    result = approach_speeds(*arrays, ["link4/head", "link3/head"], np.array([0.03, 0.03]),
                             rules, LWA4, stride=7)
    assert result.parts == ["head"] and np.allclose(result.t, t[::7])
    d = 0.2 - result.t
    assert np.allclose(result.speed[:, 0], 0.05)
    assert np.isnan(result.limit[d >= 0.15, 0]).all() and (result.limit[d < 0.03, 0] == 0).all()
    i = int(np.flatnonzero((d < 0.15) & (d >= 0.03))[0])
    J = arm.point_jacobian(Q, "link4", points[0, 0])
    assert result.limit[i, 0] == pytest.approx(
        rules.limit_speed("head", arm.effective_mass(Q, J, n)))


def test_a_part_pressing_on_the_base_column_is_unavoidable():
    """Link 1 turns about the vertical only: a part pushing at it horizontally, towards its
    axis, meets a point no joint can move away."""
    arm = ArmAtSample(LWA4)
    radial = np.array([1.0, 0.0, 0.0])
    point = _link_point(arm, 1) + 0.05 * radial  # on the column's surface
    arrays = list(_contact_arrays(1, radial, 0.0, 0.01))
    arrays[5] = np.tile(point, (arrays[0].size, 1, 1))
    result = monitor_contacts(*arrays, ["link1/hand_left"], np.array([0.03]), np.array([0.04]),
                              ContactRules(True, 0.06, 0.15), LWA4)
    assert result["contact_list"][0]["cause"] == UNAVOIDABLE
    assert result["contact_list"][0]["arm_retreat_speed_m_s"] < 1e-6


def test_with_a_tracker_margin_the_row_holds_for_every_true_geometry_within_it():
    """On a perceived pair (margin m), the bound is taken at the least true distance d − m and
    lowered by sin θ |v_c⊥|, sin θ = m / (d + R): the true approach speed −n̂ᵀv_c then stays
    within the true bound for every normal n̂ within θ of the seen one."""
    m, radii, across = 0.02, 0.12, 0.1
    v_max = 0.06  # the face's cap (its quasi-static speed at this m_R is higher)
    distance = 0.1
    bound_at = {}
    for margin, speed in ((0.0, 0.0), (m, across)):
        _, _, d_at, M, jtu, qdot, acc, drift, rate = _region_rows(
            "head", distance, 0.03 + margin, margin, radii, speed)
        bound_at[margin] = -(d_at + jtu @ acc + drift) / 20.0 - jtu @ qdot
    assert bound_at[0.0] == pytest.approx(CONTACT_SPEED_TARGET * v_max)
    sin_theta = m / (distance + radii)
    assert bound_at[m] == pytest.approx(CONTACT_SPEED_TARGET * v_max - sin_theta * across)
    # the link point at the row's bound towards the seen normal, `across` m/s across it:
    # every true normal within θ sees at most the bound the truth allows
    theta = np.arcsin(sin_theta)
    for phi in np.linspace(-theta, theta, 41):
        true_speed = bound_at[m] * np.cos(phi) + across * np.sin(abs(phi))
        assert true_speed <= CONTACT_SPEED_TARGET * v_max + 1e-12
    # the lead before the activation distance starts at d − m: no head start from the margin
    at_lead = 0.15 + 0.01
    _, _, d_lead, M, jtu, qdot, acc, drift, rate = _region_rows("head", at_lead, 0.03 + m, m,
                                                                radii, 0.0)
    lead = -(d_lead + jtu @ acc + drift) / 20.0 - jtu @ qdot  # no lead, so no rate term
    assert lead == pytest.approx(CONTACT_SPEED_TARGET * v_max)  # (at_lead − m) < 0.15


@pytest.mark.parametrize("slide, lowering", [((2.0, 0.01), 0.01), ((0.3, 0.1), 0.006)])
def test_the_row_is_lowered_by_how_far_the_critical_point_may_slide(slide, lowering):
    """With the margin m = 0.02 the bound also drops by min(m |ω × ê| g, |ω × ê| L)."""
    m, radii = 0.02, 0.12
    bounds = []
    for terms in ((0.0, 0.0), slide):
        _, _, d_at, M, jtu, qdot, acc, drift, rate = _region_rows(
            "head", 0.1, 0.03 + m, m, radii, 0.0, terms)
        bounds.append(-(d_at + jtu @ acc + drift) / 20.0 - jtu @ qdot)
    assert bounds[0] - bounds[1] == pytest.approx(lowering)


def _pair_terms(kinematics, segment, body, extent, radius=0.03, link_radius=0.04):
    motion = np.zeros((1, 18))
    motion[0, :6] = segment
    return critical_points(np.zeros(1), np.array([body]), np.zeros(1), np.array([extent]),
                           np.array([link_radius]), np.array([0]), np.array([radius]), motion,
                           np.array([False]), False, kinematics.origins, kinematics.screws,
                           kinematics.screw_rates, kinematics.twists)


@pytest.mark.parametrize("sphere", [True, False])
def test_the_true_approach_speed_stays_within_what_the_seen_pair_exposes(sphere):
    """A part seen with an error of at most m (a sphere anywhere within m; a segment displaced
    by at most m): the link's speed towards the true part, at the true critical point, is at
    most the seen one + sin θ |v_c⊥| + min(g m, L) |ω × ê|, on links 3 and 4 at random states.
    Without the slide term it is not (by up to some 10 mm/s here)."""
    chain = ChainKinematics(LWA4.plant, LWA4.plant.GetFrameByName(LWA4.tool_frame))
    rng = np.random.default_rng(3)
    m, excess, excess_without = 0.01, -np.inf, -np.inf
    for trial in range(80):
        q, qdot = rng.uniform(-2, 2, 7), rng.uniform(-1.5, 1.5, 7)
        kinematics = chain(q, qdot)
        body, extent = (6, 0.0824) if trial % 2 else (4, 0.317)
        axis = extent * kinematics.screws[body, :3]
        point = kinematics.origins[body] + rng.uniform(0, 1) * axis
        normal = rng.normal(size=3)
        normal -= normal @ axis / (axis @ axis) * axis
        centre = point + rng.uniform(0.08, 0.2) * normal / np.linalg.norm(normal)
        half = 0.0 if sphere else rng.uniform(0.015, 0.1)
        along = rng.normal(size=3)
        segment = np.concatenate([centre - half * along / np.linalg.norm(along),
                                  centre + half * along / np.linalg.norm(along)])
        distance, _, _, JTu, _, _, _, _, across = _pair_terms(kinematics, segment, body, extent)
        seen = -(JTu[0] @ qdot)
        sin_theta = m / (distance[0] + 0.07)
        without = seen + sin_theta * across[0, 0]
        bound = without + min(m * across[0, 1], across[0, 2])
        for _ in range(60):
            shift = rng.normal(size=3)
            shift *= m * rng.uniform() ** (1 / 3) / np.linalg.norm(shift)
            true_JTu = _pair_terms(kinematics, segment + np.tile(shift, 2), body, extent)[3]
            true = -(true_JTu[0] @ qdot)
            excess, excess_without = max(excess, true - bound), max(excess_without,
                                                                    true - without)
    assert excess <= 1e-9
    assert excess_without > 1e-3


def test_escaping_a_hand_through_the_arm_does_not_run_it_at_the_face():
    """The adversarial family's scene 18 of seed 0 through the camera: a hand passes through
    link 3 at 2.95 s. Escaping it, link 3 must not approach the head faster than the face's
    cap: stage 4 softens the rows of the parts that permit contact before the face's. With
    every contact row softened at once it ran at the head at 1.8× the cap for 225 ticks."""
    from lwa4_drake.results.metrics import compute_metrics
    from lwa4_drake.robot.lwa4 import default_joint_limits
    from lwa4_drake.simulation.scenario import scenario_from_document
    from lwa4_drake.simulation.simulate import simulate
    from lwa4_drake.studies.campaign.methods import method_overrides
    from lwa4_drake.studies.campaign.person_scenes import person_scene_document

    document = person_scene_document(0, 18, "scene_0018", "random")
    scenario = scenario_from_document(document, "scene_0018", [
        *method_overrides("serve@sensing"), "duration=4.0", "trajectory.allowed_delay=0.0"])
    series = simulate(scenario)
    assert series.status == "ok"
    monitor = compute_metrics(series, scenario, default_joint_limits())["person"][
        "contact_monitor"]
    assert monitor["contacts"] >= 1 and monitor["pass_through_samples"] > 0  # the hand's
    assert monitor["robot_approach_violations"] == 0
