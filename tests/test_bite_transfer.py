"""Outside-mouth bite transfer (person/bite_transfer.py): where the spoon has arrived, the
lean that brings the mouth to it, the person's trigger, the intended contact, and take_bite
on serve_still seen by the default cameras."""

import numpy as np
import pytest
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.person.anthropometry import Percentile, dimensions
from lwa4_drake.person.bite_transfer import (
    CHECK_PERIOD_S,
    SPOON_ARRIVAL_M,
    TakeBite,
    bite_lean,
    own_time,
    spoon_arrived,
    standoff_point,
    take_bite_motion,
)
from lwa4_drake.person.body import PART_NAMES, POSE_NAMES, SeatedBody
from lwa4_drake.person.contact_monitor import INTENDED, UNAVOIDABLE, BiteContacts, ContactRules
from lwa4_drake.person.contact_monitor import monitor_contacts
from lwa4_drake.person.motion_bounds import EVERYDAY_ACCELERATION_M_S2
from lwa4_drake.person.motion_source import PersonMotion
from lwa4_drake.person.motions import MotionKind, make_motion
from lwa4_drake.results.metrics import compute_metrics
from lwa4_drake.robot.lwa4 import default_joint_limits
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.simulation.simulate import simulate
from tests.test_power_force_limiting import LWA4, _contact_arrays

NEUTRAL = np.zeros(len(POSE_NAMES))
BITE = TakeBite(dwell=0.5, lean_in=1.0, hold=0.6, withdraw=1.0, depth=0.07)


def _body(percentile: Percentile = Percentile.P50) -> SeatedBody:
    return SeatedBody(dimensions(percentile), np.array([0.62, 0.0, -0.3]), np.pi)


@pytest.mark.parametrize("percentile", list(Percentile))
@pytest.mark.parametrize("depth", [0.025, 0.07, 0.15])
def test_the_lean_brings_the_mouth_forward_by_the_depth_and_keeps_the_face_level(percentile,
                                                                                  depth):
    body = _body(percentile)
    lean = bite_lean(body, depth)
    forward = body.facing(NEUTRAL)
    moved = body.mouth_point(lean) - body.mouth_point(NEUTRAL)
    assert moved @ forward == pytest.approx(depth, abs=1e-9)
    np.testing.assert_allclose(body.facing(lean), forward, atol=1e-12)
    # a lean of a few degrees: the mouth drops by (1 − cos α)/sin α of the depth
    alpha = lean[POSE_NAMES.index("lean")]
    assert 0 < alpha < np.radians(20)
    assert -moved[2] == pytest.approx(depth * (1 - np.cos(alpha)) / np.sin(alpha), rel=1e-6)


def test_a_lean_past_reach_is_a_clear_error():
    with pytest.raises(ValueError, match="not 0.600 m"):
        bite_lean(_body(), 0.6)


def test_the_spoon_has_arrived_within_the_tolerance_of_the_standoff_and_with_the_mouth_still():
    body = _body()
    point = standoff_point(body, NEUTRAL, 0.07)
    np.testing.assert_allclose(point - body.mouth_point(NEUTRAL),
                               0.07 * body.facing(NEUTRAL), atol=1e-12)
    still = np.zeros_like(NEUTRAL)
    side = np.cross(body.facing(NEUTRAL), [0.0, 0.0, 1.0])
    assert spoon_arrived(body, NEUTRAL, still, 0.07, point + 0.99 * SPOON_ARRIVAL_M * side)
    assert not spoon_arrived(body, NEUTRAL, still, 0.07, point + 1.01 * SPOON_ARRIVAL_M * side)
    nodding = still.copy()
    nodding[POSE_NAMES.index("head_pitch")] = 0.5  # rad/s: the mouth some 5 cm/s
    assert not spoon_arrived(body, NEUTRAL, nodding, 0.07, point)


@pytest.mark.parametrize("percentile", list(Percentile))
def test_the_bite_keeps_within_every_parts_everyday_bound(percentile):
    """The lean's accelerations, for the tracker's margins (person/motion_bounds.py): under
    0.4 of each part's everyday bound at the shortest stroke the feeding family draws (1 s)."""
    body = SeatedBody(dimensions(percentile), np.zeros(3), 0.0)
    motion = take_bite_motion(body, BITE, 0.0)
    for part, value in zip(PART_NAMES, motion.peak_accelerations(body, 1e-3), strict=True):
        assert value <= 0.4 * EVERYDAY_ACCELERATION_M_S2[part] + 1e-12, part
    assert motion.peak_speed(body) < 0.15  # m/s: a lean, not a lunge


def test_the_person_leans_in_once_the_spoon_has_held_its_standoff_for_the_dwell():
    """PersonMotion alone, the tool point fixed: where the spoon has arrived he leans in at
    the first check past the dwell; where it is 1 cm off, never."""
    body = _body()
    still = make_motion(MotionKind.STILL, 0.0, 0, 1.0, body)
    point = standoff_point(body, NEUTRAL, BITE.depth)
    lean = NEUTRAL.copy()
    for offset, leans in ((np.zeros(3), True), (np.array([0.0, 0.01, 0.0]), False)):
        person = PersonMotion(SceneGraph(), body, still, [], bite=BITE, standoff=BITE.depth)
        person.set_tool(0, point + offset)
        simulator = Simulator(person)
        context = simulator.get_mutable_context()
        person.GetInputPort("body_poses").FixValue(context, [RigidTransform()])
        simulator.AdvanceTo(BITE.dwell + BITE.lean_in + 0.05)
        lean = person.GetOutputPort("pose").Eval(context)[:len(POSE_NAMES)]
        if leans:
            began = context.get_discrete_state().get_vector().get_value()[1]
            assert began == pytest.approx(BITE.dwell, abs=CHECK_PERIOD_S / 2)
            moved = body.mouth_point(lean) - body.mouth_point(NEUTRAL)
            assert moved @ body.facing(NEUTRAL) == pytest.approx(BITE.depth, abs=1e-9)
        else:
            np.testing.assert_array_equal(lean, NEUTRAL)


def test_his_own_motion_pauses_while_he_takes_the_bite_and_waits_for_his_rest():
    """A nod (0.5 s strokes from t = 0) with the spoon already at the standoff: he leans in
    only once the nod is over and the dwell has passed at rest; after the bite the nod's
    time goes on from where it paused."""
    body = _body()
    nod = make_motion(MotionKind.NOD, 0.0, 0, 1.0, body)
    person = PersonMotion(SceneGraph(), body, nod, [], bite=BITE, standoff=BITE.depth)
    person.set_tool(0, standoff_point(body, NEUTRAL, BITE.depth))
    simulator = Simulator(person)
    context = simulator.get_mutable_context()
    person.GetInputPort("body_poses").FixValue(context, [RigidTransform()])
    simulator.AdvanceTo(nod.end_time + BITE.dwell + 0.05)
    began = context.get_discrete_state().get_vector().get_value()[1]
    assert began == pytest.approx(nod.end_time + BITE.dwell, abs=CHECK_PERIOD_S)
    assert own_time(began + 0.3, began, BITE.duration) == began
    assert own_time(began + BITE.duration + 0.2, began, BITE.duration) == pytest.approx(
        began + 0.2)
    assert own_time(1.0, np.nan, BITE.duration) == 1.0


def test_a_contact_of_the_leaning_face_with_the_still_tool_is_intended():
    """A face creeping into the still tool: intended while he takes the bite (its limit the
    face's quasi-static 65 N), unavoidable for a face that no contact is permitted with
    otherwise; a contact on another link is never the bite's."""
    arrays = _contact_arrays(4, np.array([0.6, 0.0, 0.8]), 0.0, 5.0)
    bite = BiteContacts(np.ones(arrays[0].size, dtype=bool), "link4", frozenset({"face"}))
    rules = ContactRules(True, 0.06, 0.15)
    for key, expected in (("link4/face", INTENDED), ("link3/face", UNAVOIDABLE)):
        contact = monitor_contacts(*arrays, [key], np.array([0.005]), np.array([0.04]), rules,
                                   LWA4, bite)["contact_list"][0]
        assert contact["cause"] == expected
        assert contact["force_limit_n"] == (65.0 if expected == INTENDED else None)
    outside = BiteContacts(np.zeros(arrays[0].size, dtype=bool), "link4", frozenset({"face"}))
    contact = monitor_contacts(*arrays, ["link4/face"], np.array([0.005]), np.array([0.04]),
                               rules, LWA4, outside)["contact_list"][0]
    assert contact["cause"] == UNAVOIDABLE


@pytest.mark.parametrize("override, message", [
    ("person.take_bite.lean_in=0", "person.take_bite.lean_in: must be > 0"),
    ("person.take_bite.dwell=-1", "person.take_bite.dwell: must be >= 0"),
    ("person.spoon_standoff=0.6", "person.take_bite: a lean of up to 30 deg"),
    ("person.take_bite.lean_in=0.2", "person.take_bite: the lean .* over its everyday bound"),
    ("person.max_speed=0.1", "person.take_bite: the lean reaches 0.13"),
])
def test_a_bite_that_cannot_be_taken_is_a_one_line_error(override, message):
    with pytest.raises(ScenarioError, match=message) as error:
        load_scenario("serve_still", ["person.take_bite.enabled=true", override])
    assert "\n" not in str(error.value)


def test_take_bite_on_serve_still_seen_by_the_default_cameras():
    """serve_still with the cameras (the body's at 30 Hz, 50 ms; the face's at 90 Hz, 20 ms)
    and the person taking the bite: delivered; he leans in once the spoon has held its
    standoff for the dwell; the tool gives way to him (the filter keeps its 5 mm from the
    head), judged on the true person: no approach violation, no contact, within limits."""
    scenario = load_scenario("serve_still", ["perception.enabled=true",
                                             "person.take_bite.enabled=true", "duration=10.0",
                                             "trajectory.allowed_delay=3.0"])
    series = simulate(scenario)
    assert series.status == "ok"
    metrics = compute_metrics(series, scenario, default_joint_limits())
    serving, monitor = metrics["person"]["serving"], metrics["person"]["contact_monitor"]
    assert serving["delivered"]
    bite = serving["bite"]
    dwell = scenario.person.take_bite.dwell
    assert serving["delivered_at_s"] + dwell <= bite["taken_at_s"] <= \
        serving["delivered_at_s"] + dwell + 0.5
    # the lean brings his mouth 7 cm forward: the tool gives way, by more than 1 cm
    assert bite["tool_gave_way_m"] > 0.01
    assert monitor["robot_approach_violations"] == 0 and monitor["contacts"] == 0
    assert monitor["clearance_rule_violations"] == 0
    assert metrics["within_limits"]
    # once he withdraws the food is off the spoon: from the next tick the path is on its way
    # home; it brakes what approach it had (ṡ < 0 on the way back) and never heads for his
    # face again
    b = scenario.person.take_bite
    after = series.t >= bite["taken_at_s"] + b.lean_in + b.hold + 2 * scenario.control.period
    s, length = series.path[after, 0], series.path[0, 3] / 2
    braked = np.argmax(np.diff(s) >= 0.0)
    s = s[braked:]
    assert after.any() and np.all(s >= length) and braked * scenario.log_period < 0.5
    # (the filter may still hold it back by a hair, near the start)
    assert np.max(np.maximum.accumulate(s) - s) < 1e-3 and s[-1] > length + 0.05
