"""The everyday motions of a meal (person/motions.py): nod, reach_cup, wipe_mouth, shift_seat
keep the speed bound, start and end at rest, and do what they are named for; the seeded meal
sequence is a pure function of its seed, keeps the bound by slowing down, and its plan says
where each motion starts."""

from __future__ import annotations

import numpy as np
import pytest

from lwa4_drake.person.anthropometry import Percentile, dimensions
from lwa4_drake.person.body import PART_NAMES, POSE_NAMES, SeatedBody
from lwa4_drake.person.motions import (
    DEFAULT_MAX_SPEED_M_S,
    DRINKING,
    HAND_AT_FACE,
    MEAL_COUNT,
    MEAL_KINDS,
    MEAL_REST_S,
    NEUTRAL,
    SCRIPTED,
    SEAT_PUSH,
    KeyframeMotion,
    MotionKind,
    make_motion,
    meal_plan,
)
from lwa4_drake.simulation.scenario import load_scenario

ZERO = np.zeros(len(POSE_NAMES))
PART = {name: i for i, name in enumerate(PART_NAMES)}
#: serve_still's seat: 0.62 m in front of the arm's base, 0.3 m below it, facing the base
SERVE_SEAT = (0.62, 0.0, -0.3)
EVERYDAY = [MotionKind.NOD, MotionKind.REACH_CUP, MotionKind.WIPE_MOUTH, MotionKind.SHIFT_SEAT]


def serve_body(percentile: Percentile = Percentile.P50) -> SeatedBody:
    return SeatedBody(dimensions(percentile), np.array(SERVE_SEAT), np.pi)


def in_seat(body: SeatedBody, point: np.ndarray) -> np.ndarray:
    """A world point in the seat frame (x ahead of the person, y to his left, z up)."""
    return body.seat_rotation.T @ (np.asarray(point) - body.seat_position)


def part(body: SeatedBody, pose: np.ndarray, name: str) -> np.ndarray:
    """The part's segment [start, end] in the seat frame, (2, 3)."""
    row = body.segments(pose, ZERO, ZERO)[PART[name]]
    return np.array([in_seat(body, row[:3]), in_seat(body, row[3:6])])


def assert_still(body: SeatedBody, motion: KeyframeMotion, name: str) -> None:
    """Part `name` stays where the neutral pose has it, all through `motion`."""
    for tk in np.linspace(motion.times[0], motion.times[-1], 40):
        assert part(body, motion(tk)[0], name) == pytest.approx(part(body, NEUTRAL, name),
                                                                abs=1e-12)


def nearest_on(segment: np.ndarray, point: np.ndarray) -> np.ndarray:
    a, e = segment[0], segment[1] - segment[0]
    return a + np.clip((point - a) @ e / (e @ e), 0.0, 1.0) * e


def measured_peak(body: SeatedBody, motion: KeyframeMotion, count: int = 1501) -> float:
    """The largest part-end speed from segments() at instants other than peak_speed's."""
    ts = np.linspace(motion.times[0], motion.end_time, count)
    return max(float(np.linalg.norm(body.segments(*motion(t))[:, 6:12].reshape(-1, 2, 3),
                                    axis=2).max()) for t in ts)


# --- the scripted everyday motions -------------------------------------------------------------

@pytest.mark.parametrize("percentile", list(Percentile))
@pytest.mark.parametrize("kind", EVERYDAY)
def test_everyday_motions_keep_the_bound_and_rest_at_both_ends(kind, percentile):
    body = serve_body(percentile)
    motion = make_motion(kind, 1.5, 0, DEFAULT_MAX_SPEED_M_S, body)
    assert motion.peak_speed(body) <= DEFAULT_MAX_SPEED_M_S
    assert measured_peak(body, motion) <= DEFAULT_MAX_SPEED_M_S * (1 + 1e-6)
    assert motion.times[0] == 1.5 and motion.end_time > 1.5 + 1.0
    for t in (0.0, 1.5, motion.end_time, motion.end_time + 3.0):
        pose, rate, acceleration = motion(t)
        assert pose == pytest.approx(NEUTRAL, abs=1e-15)
        assert rate == pytest.approx(ZERO, abs=1e-12)
        assert acceleration == pytest.approx(ZERO, abs=1e-12)
    # and it moves in between
    q, _, _ = motion.sample(np.linspace(1.5, motion.end_time, 200))
    assert np.abs(q).max() > np.radians(10)


@pytest.mark.parametrize("kind", EVERYDAY)
def test_everyday_motions_refuse_a_bound_they_would_break(kind):
    body = serve_body(Percentile.P95)
    peak = make_motion(kind, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body).peak_speed(body)
    with pytest.raises(ValueError, match=kind.value):
        make_motion(kind, 0.0, 0, 0.9 * peak, body)
    make_motion(kind, 0.0, 0, 1.001 * peak, body)


def test_the_p50_peaks_at_the_serve_seat():
    """The numbers the module's comments give (P50, serve_still's seat)."""
    body = serve_body()
    peaks = {kind: make_motion(kind, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body).peak_speed(body)
             for kind in EVERYDAY}
    # the nod's fastest point is the nose's tip (person/head.py), 0.2 m from the pitch axis
    assert peaks[MotionKind.NOD] == pytest.approx(0.116, abs=0.005)
    assert peaks[MotionKind.REACH_CUP] == pytest.approx(0.92, abs=0.01)
    assert peaks[MotionKind.WIPE_MOUTH] == pytest.approx(0.89, abs=0.01)
    assert peaks[MotionKind.SHIFT_SEAT] == pytest.approx(0.33, abs=0.01)


def test_nod_pitches_the_head_down_twice_and_back():
    body = serve_body()
    motion = make_motion(MotionKind.NOD, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body)
    pitch = POSE_NAMES.index("head_pitch")
    others = [i for i in range(len(POSE_NAMES)) if i != pitch]
    assert not motion.poses[:, others].any()  # the head's pitch alone
    ts = np.arange(0.0, motion.end_time + 1e-9, 0.01)
    q, _, _ = motion.sample(ts)
    angle = np.degrees(q[:, pitch])
    assert angle.max() == pytest.approx(15.0, abs=1e-6)
    assert angle.min() >= -1e-9  # down only (positive is down)
    # two nods: the pitch goes over 10° twice, back under 1° between and at the end
    over = angle > 10.0
    assert np.count_nonzero(over[1:] & ~over[:-1]) == 2
    assert angle[-1] == pytest.approx(0.0, abs=1e-9)
    # the face turns down: the head's forward direction dips at the nod's bottom
    bottom = motion.poses[1]
    assert body.facing(bottom)[2] < -0.2 and body.facing(motion.poses[-1])[2] == pytest.approx(0)


@pytest.mark.parametrize("percentile", list(Percentile))
def test_reach_cup_brings_the_left_hand_from_the_table_to_the_mouth_and_back(percentile):
    body = serve_body(percentile)
    motion = make_motion(MotionKind.REACH_CUP, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body)
    t = motion.times
    # the keyframes: grasp (1, 2), drinking (3, 4), release (5, 6), neutral (7)
    assert np.array_equal(motion.poses[1], motion.poses[2])
    assert np.array_equal(motion.poses[5], motion.poses[1])  # put back where it was taken
    assert motion.poses[3] == pytest.approx(DRINKING) and motion.poses[4] == pytest.approx(DRINKING)
    neutral_hand = part(body, NEUTRAL, "hand_left")
    # at the cup: on the table (about the neutral hand's height), ahead and to his left
    grasp = part(body, motion((t[1] + t[2]) / 2)[0], "hand_left")
    offset = grasp[1] - neutral_hand[1]
    assert offset[0] > 0.08 and offset[1] > 0.12 and abs(offset[2]) < 0.05
    assert np.linalg.norm(offset) > 0.15
    # drinking: the hand's end within a few cm of the mouth, for the whole sip
    for tk in np.linspace(t[3], t[4], 7):
        pose = motion(tk)[0]
        end = body.segments(pose, ZERO, ZERO)[PART["hand_left"], 3:6]
        assert np.linalg.norm(end - body.mouth_point(pose)) < 0.05
    # the head tilts back to drink
    assert motion((t[3] + t[4]) / 2)[0][POSE_NAMES.index("head_pitch")] < 0
    # put back: the hand is at the cup's place again, then back at neutral
    release = part(body, motion((t[5] + t[6]) / 2)[0], "hand_left")
    assert release == pytest.approx(grasp, abs=1e-12)
    assert part(body, motion(t[-1])[0], "hand_left") == pytest.approx(neutral_hand, abs=1e-12)
    assert_still(body, motion, "hand_right")  # the bowl's side


@pytest.mark.parametrize("percentile", list(Percentile))
def test_wipe_mouth_strokes_sideways_across_the_mouth(percentile):
    body = serve_body(percentile)
    motion = make_motion(MotionKind.WIPE_MOUTH, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body)
    t = motion.times
    assert motion.poses[1] == pytest.approx(HAND_AT_FACE)
    assert motion.poses[5] == pytest.approx(HAND_AT_FACE)
    radius = body.parts[PART["hand_right"]].radius
    sideways, gaps = [], []
    for tk in np.linspace(t[1], t[5], 161):  # the wipe: from the hand at the face and back
        pose = motion(tk)[0]
        hand = part(body, pose, "hand_right")
        mouth = in_seat(body, body.mouth_point(pose))
        nearest = nearest_on(hand, mouth)
        gaps.append(np.linalg.norm(mouth - nearest) - radius)
        sideways.append(nearest[1] - mouth[1])
    assert max(abs(g) for g in gaps) < 0.03  # the hand stays at the mouth
    assert max(sideways) - min(sideways) > 0.04  # and wipes across it
    assert min(sideways) < -0.005 and max(sideways) > 0.02  # from his right to his left
    # by small changes of abduction and rotation only
    wipe = motion.poses[2:5] - HAND_AT_FACE
    moved = {POSE_NAMES[i] for i in np.flatnonzero(np.abs(wipe).max(axis=0) > 0)}
    assert moved == {"shoulder_abduction_right", "shoulder_rotation_right"}
    assert np.degrees(np.abs(wipe).max()) <= 12.0
    assert_still(body, motion, "hand_left")  # on its armrest


@pytest.mark.parametrize("percentile", list(Percentile))
def test_shift_seat_leans_with_the_hands_on_the_thighs_and_settles(percentile):
    body = serve_body(percentile)
    motion = make_motion(MotionKind.SHIFT_SEAT, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body)
    assert motion.poses[1] == pytest.approx(SEAT_PUSH)
    lean = POSE_NAMES.index("lean")
    assert np.degrees(motion.poses[:, lean]).max() == pytest.approx(15.0)
    assert motion.poses[:, lean].min() >= 0.0  # never behind the backrest
    push = motion.poses[1]
    for side in ("left", "right"):
        hand, thigh = part(body, push, f"hand_{side}"), part(body, push, f"thigh_{side}")
        # the hand lies on the thigh: its capsule touches the thigh's (within 2 cm)
        ts = np.linspace(0, 1, 101)
        a = hand[0] + ts[:, None] * (hand[1] - hand[0])
        b = thigh[0] + ts[:, None] * (thigh[1] - thigh[0])
        distance = np.linalg.norm(a[:, None] - b[None], axis=2).min()
        gap = distance - body.parts[PART[f"hand_{side}"]].radius - body.parts[
            PART[f"thigh_{side}"]].radius
        assert abs(gap) < 0.02, side
    # the eyes stay nearly level while he leans (the head up against the lean)
    assert abs(body.facing(push)[2]) < 0.1
    # the approximation: no seat translation, the thighs never move
    thighs = body.segments(NEUTRAL, ZERO, ZERO)[[PART["thigh_left"], PART["thigh_right"]]]
    for tk in np.linspace(0, motion.end_time, 30):
        seg = body.segments(*motion(tk))
        assert seg[[PART["thigh_left"], PART["thigh_right"]]] == pytest.approx(thighs, abs=1e-12)


# --- the meal ----------------------------------------------------------------------------------

def test_meal_is_a_keyframe_motion_deterministic_for_a_seed():
    body = serve_body()
    a = make_motion(MotionKind.MEAL, 2.0, 5, DEFAULT_MAX_SPEED_M_S, body)
    b = make_motion("meal", 2.0, 5, DEFAULT_MAX_SPEED_M_S, serve_body())
    assert isinstance(a, KeyframeMotion)
    assert np.array_equal(a.times, b.times) and np.array_equal(a.poses, b.poses)
    assert meal_plan(2.0, 5, DEFAULT_MAX_SPEED_M_S, body) == meal_plan(
        2.0, 5, DEFAULT_MAX_SPEED_M_S, serve_body())
    assert a.times[0] == 2.0
    assert not a.poses[0].any() and not a.poses[-1].any()


def test_meals_differ_between_seeds():
    body = serve_body()
    motions = [make_motion(MotionKind.MEAL, 0.0, seed, DEFAULT_MAX_SPEED_M_S, body)
               for seed in range(20)]
    distinct = {(m.times.tobytes(), m.poses.tobytes()) for m in motions}
    assert len(distinct) >= 15
    plans = [meal_plan(0.0, seed, DEFAULT_MAX_SPEED_M_S, body) for seed in range(20)]
    assert len({tuple(kind for kind, _ in plan) for plan in plans}) >= 10
    assert {len(plan) for plan in plans} == set(range(MEAL_COUNT[0], MEAL_COUNT[1] + 1))
    drawn = {kind for plan in plans for kind, _ in plan}
    assert drawn == {kind.value for kind in MEAL_KINDS}


@pytest.mark.parametrize("percentile", list(Percentile))
@pytest.mark.parametrize("max_speed", [0.5, DEFAULT_MAX_SPEED_M_S])
def test_meal_keeps_the_speed_bound(max_speed, percentile):
    body = serve_body(percentile)
    for seed in range(4):
        motion = make_motion(MotionKind.MEAL, 0.0, seed, max_speed, body)
        assert motion.peak_speed(body) <= max_speed
        assert measured_peak(body, motion, 2001) <= max_speed * (1 + 1e-6)


def test_a_slower_meal_stretches_its_fast_motions_only():
    body = serve_body(Percentile.P95)
    seeds = [seed for seed in range(40)
             if any(kind in ("reach_cup", "raise_hand", "wipe_mouth")
                    for kind, _ in meal_plan(0.0, seed, DEFAULT_MAX_SPEED_M_S, body))]
    assert seeds
    for seed in seeds[:3]:
        fast = make_motion(MotionKind.MEAL, 0.0, seed, DEFAULT_MAX_SPEED_M_S, body)
        slow = make_motion(MotionKind.MEAL, 0.0, seed, 0.5, body)
        # the same poses in the same order, later
        assert np.array_equal(fast.poses, slow.poses)
        assert slow.end_time > fast.end_time
        assert slow.peak_speed(body) > 0.45  # slowed to the bound, not far below it
        # a scripted motion would refuse this bound instead
        with pytest.raises(ValueError):
            make_motion(MotionKind.REACH_CUP, 0.0, 0, 0.5, body)
    # a slow motion alone (the nod) is not stretched
    nods = [seed for seed in range(40)
            if [kind for kind, _ in meal_plan(0.0, seed, DEFAULT_MAX_SPEED_M_S, body)] == ["nod"]]
    assert nods
    assert np.array_equal(make_motion(MotionKind.MEAL, 0.0, nods[0], 0.5, body).times,
                          make_motion(MotionKind.NOD, 0.0, 0, 0.5, body).times)


@pytest.mark.parametrize("max_speed", [0.5, DEFAULT_MAX_SPEED_M_S])
@pytest.mark.parametrize("seed", [0, 1, 2, 3, 7])
def test_meal_plan_agrees_with_the_motion(seed, max_speed):
    body = serve_body()
    start = 1.25
    plan = meal_plan(start, seed, max_speed, body)
    motion = make_motion(MotionKind.MEAL, start, seed, max_speed, body)
    assert MEAL_COUNT[0] <= len(plan) <= MEAL_COUNT[1]
    assert len({kind for kind, _ in plan}) == len(plan)  # no motion twice
    assert plan[0][1] == start
    spans = []
    for k, (kind, begin) in enumerate(plan):
        strokes = SCRIPTED[MotionKind(kind)]
        # the motion's keyframes from `begin` on are the scripted motion's poses
        first = int(np.flatnonzero(motion.times == begin)[0])  # a keyframe, exactly
        assert motion.poses[first] == pytest.approx(NEUTRAL)
        assert motion.poses[first + 1:first + 1 + len(strokes)] == pytest.approx(
            np.array([pose for _, pose in strokes]))
        end = motion.times[first + len(strokes)]
        spans.append((begin, end))
        # it departs from the neutral pose right after its start
        assert np.abs(motion(begin + 0.05)[0]).max() > 1e-6
        if k > 0:  # after a neutral rest
            rest = begin - spans[-2][1]
            assert MEAL_REST_S[0] - 1e-9 <= rest <= MEAL_REST_S[1] + 1e-9
            for tk in np.linspace(spans[-2][1], begin, 9):
                assert motion(tk)[0] == pytest.approx(NEUTRAL, abs=1e-15)
        if max_speed == DEFAULT_MAX_SPEED_M_S:  # not slowed: the scripted motion itself
            alone = make_motion(MotionKind(kind), begin, 0, max_speed, body)
            assert end == pytest.approx(alone.end_time)
            for tk in np.linspace(begin, end, 50):
                assert motion(tk)[0] == pytest.approx(alone(tk)[0], abs=1e-9)
    assert spans[-1][1] == pytest.approx(motion.end_time)
    # the pose is away from neutral only inside a planned motion
    ts = motion.sample_times(0.005)
    q, _, _ = motion.sample(ts)
    away = ts[np.abs(q).max(axis=1) > 0]
    inside = np.zeros(away.size, dtype=bool)
    for begin, end in spans:
        inside |= (away > begin - 1e-9) & (away < end + 1e-9)
    assert inside.all()


def test_meal_plan_validates_the_bound():
    with pytest.raises(ValueError):
        meal_plan(0.0, 0, 0.0, serve_body())
    with pytest.raises(ValueError):
        make_motion(MotionKind.MEAL, 0.0, 0, -1.0, serve_body())


@pytest.mark.parametrize("motion", ["meal", "nod", "reach_cup", "wipe_mouth", "shift_seat"])
def test_a_scenario_accepts_the_new_kinds(motion):
    scenario = load_scenario("serve_still", [f"person.motion={motion}", "person.seed=3"])
    assert scenario.person.motion == motion
