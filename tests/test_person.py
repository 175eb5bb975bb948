"""The seated person (lwa4_drake/person): geometry held to the cited table, exact rates held to
finite differences, keyframe interpolation, the speed bound."""

from __future__ import annotations

import itertools
from dataclasses import fields

import numpy as np
import pytest

from lwa4_drake.person.anthropometry import (
    MEASURED,
    TABLE,
    BodyDimensions,
    Percentile,
    dimensions,
)
from lwa4_drake.person.body import PART_NAMES, POSE_NAMES, SeatedBody
from lwa4_drake.person.head import HEAD_PARTS
from lwa4_drake.person.motions import (
    DEFAULT_MAX_SPEED_M_S,
    HAND_AT_FACE,
    ISO_13855_APPROACH_SPEED_M_S,
    RANDOM_KEYFRAMES,
    RANDOM_RANGES_DEG,
    KeyframeMotion,
    MotionKind,
    make_motion,
)
from lwa4_drake.simulation.scenario import load_scenario

ZERO = np.zeros(len(POSE_NAMES))
SEAT = np.array([0.6, 0.0, -0.3])
PART = {name: i for i, name in enumerate(PART_NAMES)}


def seat_body(percentile: Percentile = Percentile.P50, position=(0.0, 0.0, 0.0),
              yaw: float = 0.0) -> SeatedBody:
    return SeatedBody(dimensions(percentile), np.array(position, dtype=float), yaw)


def seg_at(body: SeatedBody, pose=ZERO) -> np.ndarray:
    return body.segments(pose, ZERO, ZERO)


# --- the table ---------------------------------------------------------------------------------

def test_table_holds_the_cited_numbers():
    """Spot checks against Pheasant's British men 19-65 (mm): N = 1, 8, 10, 18, 22, 23, 26."""
    cited = {"stature": (1625, 1740, 1855), "sitting_height": (850, 910, 965),
             "sitting_shoulder_height": (540, 595, 645),
             "shoulder_breadth_biacromial": (365, 400, 430),
             "shoulder_elbow_length": (330, 365, 395), "elbow_fingertip_length": (440, 475, 510),
             "head_length": (180, 195, 205)}
    for name, values in cited.items():
        got = [getattr(TABLE[p], name) for p in (Percentile.P5, Percentile.P50, Percentile.P95)]
        assert got == pytest.approx([v / 1000 for v in values], abs=1e-12), name


def test_percentiles_are_monotone_in_every_dimension():
    derived = ("sitting_eye_height", "hand_length", "thigh_length", "sitting_chin_height",
               "upper_arm_radius", "hand_radius")
    for name in MEASURED + derived:
        p5, p50, p95 = (getattr(dimensions(p), name) for p in Percentile)
        assert 0 < p5 < p50 < p95, name


def test_dimensions_accepts_the_values_and_the_enum():
    assert dimensions("p50") is dimensions(Percentile.P50)
    assert len(fields(BodyDimensions)) == len(MEASURED)
    with pytest.raises(ValueError):
        dimensions("p99")


def test_sitting_eye_height_keeps_the_vertex_to_eye_distance_standing():
    for p in Percentile:
        d = dimensions(p)
        assert d.sitting_height - d.sitting_eye_height == pytest.approx(d.stature - d.eye_height)
        # and lies between the shoulder and the vertex
        assert d.sitting_shoulder_height < d.sitting_eye_height < d.sitting_height


# --- the body at pose 0 against the table --------------------------------------------------------

@pytest.mark.parametrize("percentile", list(Percentile))
def test_head_and_eyes_at_the_table_heights(percentile):
    """The cranium spans the head's length and breadth, its top at the vertex; the eyes at
    sitting eye height, 20 mm behind its front (the glabella)."""
    body, d = seat_body(percentile), dimensions(percentile)
    seg, head = seg_at(body), body.parts[PART["head"]]
    top = (seg[PART["head"], :3] + seg[PART["head"], 3:6]) / 2 + np.array([0, 0, head.radius])
    assert top[2] == pytest.approx(d.sitting_height)
    assert 2 * head.radius == pytest.approx(d.head_breadth)
    assert head.length + 2 * head.radius == pytest.approx(d.head_length)
    front = seg[PART["head"], 3] + head.radius  # the glabella, straight ahead (x)
    eye = body.eye_point(ZERO)
    assert eye[2] == pytest.approx(d.sitting_eye_height)
    assert front - eye[0] == pytest.approx(0.020)
    assert body.head_points(ZERO)[2, 2] == pytest.approx(d.sitting_height)


@pytest.mark.parametrize("percentile", list(Percentile))
def test_mouth_on_the_face_between_eyes_and_chin(percentile):
    body, d = seat_body(percentile), dimensions(percentile)
    mouth = body.mouth_point(ZERO)
    assert d.sitting_chin_height < mouth[2] < d.sitting_eye_height
    assert (d.sitting_eye_height - mouth[2]) == pytest.approx(
        2 / 3 * (d.sitting_eye_height - d.sitting_chin_height))
    # on the head's surface (the outermost of its parts there), straight ahead
    seg = seg_at(body)
    depth = max(body.parts[k].radius - segment_distance(mouth, seg[k, :3], seg[k, 3:6])
                for k in (PART[name] for name in HEAD_PARTS))
    assert depth == pytest.approx(0.0, abs=1e-9)
    assert mouth[1] == pytest.approx(0.0) and mouth[0] > 0
    assert body.facing(ZERO) == pytest.approx([1, 0, 0])


def test_the_head_stands_where_a_face_is():
    """The head's parts against a generic adult face (tests/data/face_landmarks_68.csv, placed
    with its lips' centre at the 50th percentile's): every landmark inside the model, the
    surface around the mouth (lips, the nose's base, chin and lower jaw) at most 5 mm off the
    face, and the old single capsule's faults gone (the nose outside it, 12-14 mm of it before
    the chin and the mouth's corners)."""
    from pathlib import Path

    from lwa4_drake.person.head import head_parts, surface_depth

    d = dimensions("p50")
    body = seat_body("p50")
    face = np.loadtxt(Path(__file__).parent / "data" / "face_landmarks_68.csv", delimiter=",",
                      skiprows=5)
    lips = (face[62] + face[66]) / 2  # the inner lips' middles: the lips' centre
    # the face's (across, down, back) into the head's frame (forward, across, up)
    points = np.column_stack([d.head_length / 2 - (face[:, 2] - lips[2]), face[:, 0],
                              -(face[:, 1] - lips[1])])
    parts = head_parts(d.head_length, d.head_breadth, d.sitting_height - body.mouth_height)
    depth = surface_depth(points, parts)
    around_mouth = [*range(5, 12), *range(31, 36), *range(48, 68)]
    assert depth.min() >= 0.0  # no point of the face outside the model
    assert depth[around_mouth].max() <= 0.005
    assert depth.max() <= 0.012
    old = {"head": (np.zeros(3), np.array([0.0, 0.0, d.sitting_height - d.head_length / 2
                                           - body.mouth_height]), d.head_length / 2)}
    old_depth = surface_depth(points, old)
    assert old_depth[30] < -0.015 and old_depth[[8, 48, 54]].min() > 0.011


@pytest.mark.parametrize("percentile", list(Percentile))
def test_shoulders_and_upper_arms(percentile):
    body, d = seat_body(percentile), dimensions(percentile)
    seg = seg_at(body)
    left, right = seg[PART["upper_arm_left"]], seg[PART["upper_arm_right"]]
    assert np.linalg.norm(left[:3] - right[:3]) == pytest.approx(d.shoulder_breadth_biacromial)
    assert left[2] == pytest.approx(d.sitting_shoulder_height)
    # the arms hang: their outer surfaces span the bideltoid breadth
    r_ua = body.parts[PART["upper_arm_left"]].radius
    assert left[1] - right[1] + 2 * r_ua == pytest.approx(d.shoulder_breadth_bideltoid)
    assert left[3:5] == pytest.approx(left[:2])
    # shoulder to the underside of the elbow: the upper arm, then the forearm's radius below
    r_fa = body.parts[PART["forearm_left"]].radius
    assert body.parts[PART["upper_arm_left"]].length + r_fa == pytest.approx(
        d.shoulder_elbow_length)
    shoulders = seg[PART["shoulders"]]
    assert {tuple(np.round(shoulders[:3], 12)), tuple(np.round(shoulders[3:6], 12))} == {
        tuple(np.round(left[:3], 12)), tuple(np.round(right[:3], 12))}


@pytest.mark.parametrize("percentile", list(Percentile))
def test_forearm_and_hand_reach_the_elbow_fingertip_length(percentile):
    body, d = seat_body(percentile), dimensions(percentile)
    seg = seg_at(body)
    for side in ("left", "right"):
        forearm, hand = seg[PART[f"forearm_{side}"]], seg[PART[f"hand_{side}"]]
        r_fa = body.parts[PART[f"forearm_{side}"]].radius
        r_h = body.parts[PART[f"hand_{side}"]].radius
        # elbow at 90°, the forearm horizontal and forward, the hand continuing it
        assert forearm[3:6] - forearm[:3] == pytest.approx(
            [body.parts[PART[f"forearm_{side}"]].length, 0, 0])
        assert hand[:3] == pytest.approx(forearm[3:6])
        fingertip = hand[3:6] + np.array([r_h, 0, 0])
        back_of_elbow = forearm[:3] - np.array([r_fa, 0, 0])
        assert fingertip[0] - back_of_elbow[0] == pytest.approx(d.elbow_fingertip_length)
        assert fingertip[0] - hand[0] == pytest.approx(d.hand_length)
        assert 2 * r_h == pytest.approx(d.hand_breadth)


@pytest.mark.parametrize("percentile", list(Percentile))
def test_thighs_torso_on_the_seat(percentile):
    body, d = seat_body(percentile), dimensions(percentile)
    seg = seg_at(body)
    left, right = seg[PART["thigh_left"]], seg[PART["thigh_right"]]
    r = body.parts[PART["thigh_left"]].radius
    assert left[2] - r == pytest.approx(0) and left[2] + r == pytest.approx(d.thigh_thickness)
    assert left[1] - right[1] + 2 * r == pytest.approx(d.hip_breadth_sitting)
    assert left[3] - left[0] == pytest.approx(d.thigh_length)
    torso, r_t = seg[PART["torso"]], body.parts[PART["torso"]].radius
    assert 2 * r_t == pytest.approx(d.chest_depth)
    assert torso[2] - r_t == pytest.approx(0)
    assert torso[5] + r_t == pytest.approx(d.sitting_shoulder_height)


def test_parts_are_in_the_names_order_with_capsule_lengths():
    body = seat_body()
    assert tuple(p.name for p in body.parts) == PART_NAMES
    seg = seg_at(body)
    for part, row in zip(body.parts, seg, strict=True):
        assert part.radius > 0
        assert np.linalg.norm(row[3:6] - row[:3]) == pytest.approx(part.length)


def test_seat_pose_places_the_body_in_the_world():
    """The world segments are the seat frame's, turned by the yaw and moved to the seat."""
    yaw = 2.1
    local, world = seat_body(), seat_body(position=SEAT, yaw=yaw)
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    pose = np.radians(np.linspace(-20, 40, len(POSE_NAMES)))
    rate = np.linspace(1, -1, len(POSE_NAMES))
    a, b = local.segments(pose, rate, rate), world.segments(pose, rate, rate)
    for k in range(6):
        offset = SEAT if k < 2 else 0
        assert b[:, 3 * k:3 * k + 3] == pytest.approx(a[:, 3 * k:3 * k + 3] @ R.T + offset)
    assert world.mouth_point(pose) == pytest.approx(R @ local.mouth_point(pose) + SEAT)
    assert world.facing(ZERO) == pytest.approx([c, s, 0])


def test_pose_signs():
    """lean forward, head yaw left, pitch down, arms forward, sideways and up."""
    body = seat_body()
    def pose(**deg):
        q = ZERO.copy()
        for k, v in deg.items():
            q[POSE_NAMES.index(k)] = np.radians(v)
        return q
    seg0 = seg_at(body)
    head_top = seg_at(body, pose(lean=20))[PART["head"], 3:6]
    assert head_top[0] > seg0[PART["head"], 3] + 0.1
    assert body.facing(pose(head_yaw=90)) == pytest.approx([0, 1, 0], abs=1e-12)
    assert body.facing(pose(head_pitch=90)) == pytest.approx([0, 0, -1], abs=1e-12)
    for side, sign in (("left", 1), ("right", -1)):
        elbow = seg_at(body, pose(**{f"shoulder_flexion_{side}": 90}))[PART[f"upper_arm_{side}"],
                                                                          3:6]
        assert elbow[0] > 0.3 and elbow[2] == pytest.approx(body.dims.sitting_shoulder_height)
        elbow = seg_at(body, pose(**{f"shoulder_abduction_{side}": 90}))[
            PART[f"upper_arm_{side}"], 3:6]
        assert sign * elbow[1] > 0.5
        assert elbow[2] == pytest.approx(body.dims.sitting_shoulder_height)
        wrist = seg_at(body, pose(**{f"elbow_flexion_{side}": 90}))[PART[f"forearm_{side}"], 3:6]
        assert wrist[2] > seg0[PART[f"forearm_{side}"], 5] + 0.2
        wrist = seg_at(body, pose(**{f"shoulder_rotation_{side}": 90}))[PART[f"forearm_{side}"],
                                                                          3:6]
        assert sign * wrist[1] < sign * seg0[PART[f"forearm_{side}"], 1] - 0.2  # towards midline


# --- frames ------------------------------------------------------------------------------------

def test_frames_agree_with_segments():
    body = seat_body(Percentile.P95, SEAT, np.pi)
    motion = make_motion(MotionKind.RANDOM, 0.0, 7, DEFAULT_MAX_SPEED_M_S, body)
    for t in np.linspace(0, motion.end_time, 9):
        pose, rate, acc = motion(t)
        seg = body.segments(pose, rate, acc)
        rotations, origins = body.frames(pose)
        assert origins == pytest.approx((seg[:, :3] + seg[:, 3:6]) / 2, abs=1e-12)
        for R, row, part in zip(rotations, seg, body.parts, strict=True):
            assert R.T @ R == pytest.approx(np.eye(3), abs=1e-12)
            assert np.linalg.det(R) == pytest.approx(1.0)
            assert R[:, 2] * part.length == pytest.approx(row[3:6] - row[:3], abs=1e-12)


# --- exact rates against finite differences -----------------------------------------------------

def fd_check(body: SeatedBody, path, t: float, h: float = 1e-5) -> None:
    """Velocities and accelerations of segments(path(t)) against central differences."""
    def seg(t):
        return body.segments(*path(t))
    now, before, after = seg(t), seg(t - h), seg(t + h)
    velocity = (after[:, :6] - before[:, :6]) / (2 * h)
    acceleration = (after[:, 6:12] - before[:, 6:12]) / (2 * h)
    scale_v = max(1.0, np.abs(now[:, 6:12]).max())
    scale_a = max(1.0, np.abs(now[:, 12:18]).max())
    assert np.abs(velocity - now[:, 6:12]).max() <= 1e-6 * scale_v
    assert np.abs(acceleration - now[:, 12:18]).max() <= 1e-6 * scale_a


def test_rates_on_an_arbitrary_polynomial_path():
    """θ(t) = θ0 + θ̇0 t + θ̈0 t²/2 + j t³/6 through a general pose, every joint moving."""
    rng = np.random.default_rng(3)
    body = seat_body(Percentile.P5, SEAT, 0.7)
    q0, qd0, qdd0, jerk = (rng.uniform(-1, 1, len(POSE_NAMES)) for _ in range(4))

    def path(t):
        return (q0 + qd0 * t + qdd0 * t ** 2 / 2 + jerk * t ** 3 / 6, qd0 + qdd0 * t
                + jerk * t ** 2 / 2, qdd0 + jerk * t)
    for t in (0.0, 0.3, 1.1):
        fd_check(body, path, t)


MOTIONS = [(MotionKind.STILL, 0), (MotionKind.LEAN_TO_SPOON, 0), (MotionKind.TURN_HEAD, 0),
           (MotionKind.RAISE_HAND, 0), (MotionKind.RANDOM, 1), (MotionKind.RANDOM, 2)]


@pytest.mark.parametrize(("kind", "seed"), MOTIONS)
def test_rates_along_the_motions(kind, seed):
    body = seat_body(Percentile.P50, SEAT, np.pi)
    motion = make_motion(kind, 0.5, seed, DEFAULT_MAX_SPEED_M_S, body)
    times = motion.times
    probes = [0.2, times[-1] + 0.3]
    for a, b in itertools.pairwise(times):
        probes += [a + 0.25 * (b - a), (a + b) / 2, a + 0.9 * (b - a)]
    for t in probes:
        fd_check(body, motion, t)


@pytest.mark.parametrize(("kind", "seed"), MOTIONS)
def test_parts_stay_rigid_along_the_motions(kind, seed):
    body = seat_body(Percentile.P95, SEAT, np.pi)
    motion = make_motion(kind, 0.0, seed, DEFAULT_MAX_SPEED_M_S, body)
    lengths = np.array([p.length for p in body.parts])
    for t in np.linspace(-0.5, motion.end_time + 0.5, 60):
        seg = body.segments(*motion(t))
        assert np.linalg.norm(seg[:, 3:6] - seg[:, :3], axis=1) == pytest.approx(lengths,
                                                                               abs=1e-12)
        # a rigid segment: its ends' velocities agree along it
        e = seg[:, 3:6] - seg[:, :3]
        assert np.einsum("ij,ij->i", seg[:, 9:12] - seg[:, 6:9], e) == pytest.approx(
            np.zeros(len(lengths)), abs=1e-12)


# --- keyframes ---------------------------------------------------------------------------------

def test_keyframes_are_met_with_zero_rate_and_held_outside():
    rng = np.random.default_rng(0)
    times = np.array([1.0, 1.7, 2.2, 4.0])
    poses = rng.uniform(-1, 1, (4, len(POSE_NAMES)))
    motion = KeyframeMotion(times, poses)
    for t, q in zip(times, poses, strict=True):
        pose, rate, acc = motion(t)
        assert pose == pytest.approx(q, abs=1e-15)
        assert rate == pytest.approx(ZERO, abs=1e-12) and acc == pytest.approx(ZERO, abs=1e-12)
    for t, q in ((0.0, poses[0]), (0.999, poses[0]), (4.001, poses[-1]), (50.0, poses[-1])):
        pose, rate, acc = motion(t)
        assert pose == pytest.approx(q) and not rate.any() and not acc.any()
    # halfway through a stroke: the midpoint, at 15/8 of the mean rate, with no acceleration
    pose, rate, acc = motion(1.35)
    assert pose == pytest.approx((poses[0] + poses[1]) / 2)
    assert rate == pytest.approx(15 / 8 * (poses[1] - poses[0]) / 0.7)
    assert acc == pytest.approx(ZERO, abs=1e-9)
    # the vectorized sampling is the same function
    ts = np.linspace(0, 5, 41)
    q, qd, qdd = motion.sample(ts)
    for k, t in enumerate(ts):
        expected = motion(t)
        for got, want in zip((q[k], qd[k], qdd[k]), expected, strict=True):
            assert got == pytest.approx(want, abs=1e-12)


def test_keyframe_validation():
    with pytest.raises(ValueError):
        KeyframeMotion(np.array([0.0, 0.0]), np.zeros((2, len(POSE_NAMES))))
    with pytest.raises(ValueError):
        KeyframeMotion(np.array([0.0, 1.0]), np.zeros((2, 3)))


# --- the motions -------------------------------------------------------------------------------

def test_still_is_still():
    body = seat_body()
    motion = make_motion(MotionKind.STILL, 1.0, 0, 1e-3, body)
    for t in (0.0, 1.0, 10.0):
        pose, rate, acc = motion(t)
        assert not pose.any() and not rate.any() and not acc.any()
    assert motion.peak_speed(body) == 0.0


def test_lean_to_spoon_brings_the_mouth_forward_and_back():
    body = seat_body(position=SEAT, yaw=np.pi)
    motion = make_motion("lean_to_spoon", 2.0, 0, DEFAULT_MAX_SPEED_M_S, body)
    assert motion(1.9)[0] == pytest.approx(ZERO)
    start = body.mouth_point(ZERO)
    leaning = body.mouth_point(motion(motion.times[1] + 0.1)[0])
    forward = body.facing(ZERO)
    assert (leaning - start) @ forward > 0.15
    assert np.degrees(motion.poses[1, POSE_NAMES.index("lean")]) == pytest.approx(22)
    assert body.mouth_point(motion(motion.end_time)[0]) == pytest.approx(start)


def test_turn_head_turns_right_then_left():
    body = seat_body()
    motion = make_motion(MotionKind.TURN_HEAD, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body)
    yaw = POSE_NAMES.index("head_yaw")
    assert np.degrees(motion.poses[:, yaw]).min() == pytest.approx(-45)
    assert np.degrees(motion.poses[:, yaw]).max() == pytest.approx(30)
    first = np.argmax(np.abs(motion.poses[:, yaw]) > 0)
    facing = body.facing(motion.poses[first])
    assert facing[1] / np.hypot(facing[0], facing[1]) < -0.7  # to the person's right (−y)
    assert facing[2] < -0.3  # and down, at the bowl


def test_raise_hand_brings_the_right_hand_to_the_mouth():
    for p in Percentile:
        body = seat_body(p)
        motion = make_motion(MotionKind.RAISE_HAND, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body)
        held = motion(motion.times[2] - 0.5)[0]
        assert held == pytest.approx(HAND_AT_FACE)
        seg = seg_at(body, held)
        hand = seg[PART["hand_right"]]
        gap = segment_distance(body.mouth_point(held), hand[:3], hand[3:6]) - body.parts[
            PART["hand_right"]].radius
        assert abs(gap) < 0.03
        # the left hand stays on its armrest
        assert seg[PART["hand_left"]] == pytest.approx(seg_at(body)[PART["hand_left"]])


def test_random_is_seeded_and_in_range():
    body = seat_body(Percentile.P50, SEAT, np.pi)
    a = make_motion(MotionKind.RANDOM, 1.0, 11, DEFAULT_MAX_SPEED_M_S, body)
    b = make_motion(MotionKind.RANDOM, 1.0, 11, DEFAULT_MAX_SPEED_M_S, body)
    c = make_motion(MotionKind.RANDOM, 1.0, 12, DEFAULT_MAX_SPEED_M_S, body)
    assert np.array_equal(a.times, b.times) and np.array_equal(a.poses, b.poses)
    assert a.poses.shape != c.poses.shape or not np.allclose(a.poses, c.poses)
    lo = np.radians([RANDOM_RANGES_DEG[n][0] for n in POSE_NAMES])
    hi = np.radians([RANDOM_RANGES_DEG[n][1] for n in POSE_NAMES])
    for motion in (a, c):
        assert motion.times[0] == 1.0
        assert not motion.poses[0].any() and not motion.poses[-1].any()
        assert np.all(motion.poses >= lo - 1e-12) and np.all(motion.poses <= hi + 1e-12)
        distinct = {tuple(q) for q in motion.poses[1:-1]}
        assert RANDOM_KEYFRAMES[0] <= len(distinct) <= RANDOM_KEYFRAMES[1]


@pytest.mark.parametrize("max_speed", [0.25, DEFAULT_MAX_SPEED_M_S, ISO_13855_APPROACH_SPEED_M_S])
@pytest.mark.parametrize("seed", [1, 2])
def test_random_keeps_the_speed_bound(max_speed, seed):
    body = seat_body(Percentile.P95, SEAT, np.pi)
    motion = make_motion(MotionKind.RANDOM, 0.0, seed, max_speed, body)
    peak = motion.peak_speed(body)
    assert peak <= max_speed
    assert peak > 0.5 * max_speed or max_speed > 1.0  # the bound is used, not merely kept
    # the speeds the bound is about, recomputed from segments() at other instants
    ts = np.linspace(motion.times[0], motion.end_time, 777)
    speeds = [np.linalg.norm(body.segments(*motion(t))[:, 6:12].reshape(-1, 2, 3), axis=2).max()
              for t in ts]
    assert max(speeds) <= max_speed * (1 + 1e-6)


def test_peak_speed_is_the_largest_endpoint_speed():
    body = seat_body(Percentile.P50)
    motion = make_motion(MotionKind.RAISE_HAND, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body)
    ts = motion.sample_times(1e-3)
    q, qd, _ = motion.sample(ts)
    direct = max(np.linalg.norm(body.segments(qk, qdk, ZERO)[:, 6:12].reshape(-1, 2, 3),
                                axis=2).max() for qk, qdk in zip(q, qd, strict=True))
    assert motion.peak_speed(body) == pytest.approx(direct)


@pytest.mark.parametrize("kind", [MotionKind.LEAN_TO_SPOON, MotionKind.RAISE_HAND])
def test_scripted_motions_refuse_a_bound_they_would_break(kind):
    body = seat_body(Percentile.P95)
    peak = make_motion(kind, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body).peak_speed(body)
    assert peak <= DEFAULT_MAX_SPEED_M_S
    with pytest.raises(ValueError, match=kind.value):
        make_motion(kind, 0.0, 0, 0.9 * peak, body)
    make_motion(kind, 0.0, 0, 1.001 * peak, body)


def test_turn_head_speed_bound_and_bad_bounds():
    body = seat_body()
    # the head's axis is the yaw axis: only the nod moves the head's segment end
    motion = make_motion(MotionKind.TURN_HEAD, 0.0, 0, DEFAULT_MAX_SPEED_M_S, body)
    assert 0.02 < motion.peak_speed(body) < DEFAULT_MAX_SPEED_M_S
    with pytest.raises(ValueError):
        make_motion(MotionKind.TURN_HEAD, 0.0, 0, 0.02, body)
    for bad in (0.0, -1.0):
        with pytest.raises(ValueError):
            make_motion(MotionKind.STILL, 0.0, 0, bad, body)


def segment_distance(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    e = b - a
    s = np.clip((point - a) @ e / (e @ e), 0.0, 1.0) if e @ e > 0 else 0.0
    return float(np.linalg.norm(point - (a + s * e)))


def test_the_scenario_check_and_the_diagram_share_one_motion():
    from pydrake.geometry import SceneGraph

    from lwa4_drake.person.motion_source import person_and_motion, person_motion

    scenario = load_scenario("serve_random")  # the check builds the body and its motion
    body, motion = person_and_motion(scenario.person)
    source = person_motion(SceneGraph(), scenario.person)
    assert source.motion is motion and source.body is body
    other = load_scenario("serve_random", ["person.seed=1"]).person
    assert person_and_motion(other)[1] is not motion
