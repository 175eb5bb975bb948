"""The person's prescribed motion: keyframe poses joined by minimum-jerk strokes.

Between two keyframes the pose follows the minimum-jerk profile of human
point-to-point reaching (T. Flash and N. Hogan, "The coordination of arm
movements: an experimentally confirmed mathematical model", J. Neurosci.
5(7), 1688-1703, 1985), applied to every pose coordinate:

    θ(t) = θ_i + (θ_{i+1} − θ_i) s(τ),  τ = (t − t_i)/(t_{i+1} − t_i),
    s = 10τ³ − 15τ⁴ + 6τ⁵,  ṡ = 30τ²(1 − τ)²,  s̈ = 60τ(1 − τ)(1 − 2τ),

so velocity and acceleration are zero at every keyframe, and the peak rate of
a stroke is 15/8 of its mean. Before the first keyframe the pose is the first,
after the last the last; a hold is two keyframes with the same pose.

Speed bound. ISO 13855 (positioning of safeguards with respect to the
approach speeds of parts of the human body) takes K = 1600 mm/s as the body's
approach speed (ISO_13855_APPROACH_SPEED_M_S; 2000 mm/s for a hand or arm at
separations up to 0.5 m), the speed ISO/TS 15066 lets a separation monitor
assume. The default bound here is 1.0 m/s (DEFAULT_MAX_SPEED_M_S), a brisk
voluntary arm motion of a seated person; a scenario may ask for 0.05 to 3.2.
Every motion keeps the speed of every part's segment end, sampled
every millisecond, at or below the bound (`peak_speed`); a part's surface is
the set of points within its radius of that segment, so no point of it comes
closer to anything faster than that (its spin about its own axis moves no
boundary). A scripted motion that would break the bound is an error; a random
or a meal motion stretches its strokes until it keeps it.

The kinds (MotionKind), each from the neutral pose at start_time back to it:

* still: the neutral pose for ever.
* lean_to_spoon (3.9 s): the trunk forward 22° and the head down 10° to meet
  the spoon, held, and back.
* turn_head (6 s): a look to the right and down at the bowl, then to the left.
* raise_hand (4.4 s): the right hand to the face (HAND_AT_FACE), held, back.
* nod (2 s): the head down 15° and up, twice.
* reach_cup (7.9 s): the left hand reaches for a cup beside it on the table,
  brings it to the mouth, drinks, puts it back and returns.
* wipe_mouth (5 s): the right hand to the face, three short strokes side to
  side across the mouth, back.
* shift_seat (3.4 s): shifting in the seat, approximated by the pose (the body
  has no seat translation): a forward lean with both hands pushing on the
  thighs, held, and a settle back with a small nod.
* meal: a seeded sequence of one to three of the everyday motions (MEAL_KINDS)
  joined by neutral rests (`meal_plan` names them and their start times).
* random: neutral, 3 to 6 poses drawn at random in RANDOM_RANGES_DEG, neutral:
  the adversarial family, not an everyday motion.

Durations of the everyday motions. A stroke of the drinking task lasts what
healthy subjects take for its phase: A. de los Reyes-Guzmán et al.,
"Kinematic analysis of the daily activity of drinking from a glass in a
population with cervical spinal cord injury", J. NeuroEng. Rehabil. 7:41
(2010), Table 2, control group (n = 8), medians: reaching (with grasping)
1.04 s, forward transport 0.91 s, drinking 1.37 s, back transport 1.42 s,
returning 1.28 s; peak hand velocity 0.63 to 0.72 m/s. The five phases are
those of M. Alt Murphy et al.'s drinking task ("Three-dimensional kinematic
motion analysis of a daily activity drinking from a glass: a pilot study",
J. NeuroEng. Rehabil. 3:18, 2006; M. Alt Murphy, C. Willén and K. S.
Sunnerhagen, "Kinematic variables quantifying upper-extremity performance
after stroke during reaching and drinking from a glass", Neurorehabil.
Neural Repair, 2011); the numbers here were read from de los Reyes-Guzmán's
table, not from Murphy's papers.
Where the model's hand, which has no wrist and turns with the forearm, would
go faster than the bound at a study's duration, the stroke is longer (said at
each). A nod's down-and-up cycle of 1 s (1 Hz) lies in the low-frequency band
of conversational head motion, 0.2-1.1 Hz, of J. Hale, J. A. Ward,
F. Buccheri, D. Oliver and A. F. de C. Hamilton, "Are you on my wavelength?
Interpersonal coordination in dyadic conversations", J. Nonverbal Behav. 44,
63-83 (2020) (the listener's fast nodding they found at 2.6-6.5 Hz is not
modelled). Head turns take 1 s a stroke (turn_head, our choice). Every other
number (the amplitudes, the holds, the wipe's strokes, the shift, the meal's
draws) is a choice of this module, said so where it is set.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from lwa4_drake.person.body import POSE_NAMES, SeatedBody

ISO_13855_APPROACH_SPEED_M_S = 1.6
DEFAULT_MAX_SPEED_M_S = 1.0
#: Sampling step of `peak_speed` (s).
SPEED_SAMPLE_STEP = 1e-3

N_POSE = len(POSE_NAMES)


class MotionKind(str, Enum):
    STILL = "still"
    LEAN_TO_SPOON = "lean_to_spoon"
    TURN_HEAD = "turn_head"
    RAISE_HAND = "raise_hand"
    RANDOM = "random"
    NOD = "nod"
    REACH_CUP = "reach_cup"
    WIPE_MOUTH = "wipe_mouth"
    SHIFT_SEAT = "shift_seat"
    MEAL = "meal"


def _smoothstep(tau: np.ndarray | float):
    """s, ṡ, s̈ of the quintic minimum-jerk profile at τ in [0, 1]."""
    return (tau ** 3 * (10 - 15 * tau + 6 * tau ** 2), 30 * tau ** 2 * (1 - tau) ** 2,
            60 * tau * (1 - tau) * (1 - 2 * tau))


@dataclass(frozen=True, eq=False)
class KeyframeMotion:
    """Keyframe times (k,), strictly increasing, and poses (k, len(POSE_NAMES)) in radians."""

    times: np.ndarray
    poses: np.ndarray

    def __post_init__(self) -> None:
        times = np.array(self.times, dtype=float).reshape(-1)
        poses = np.array(self.poses, dtype=float).reshape(times.size, N_POSE)
        if times.size == 0 or np.any(np.diff(times) <= 0):
            raise ValueError("keyframe times must be at least one and strictly increasing")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "poses", poses)

    @property
    def end_time(self) -> float:
        """The last keyframe's time: the pose is constant from then on."""
        return float(self.times[-1])

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pose, rate, acceleration) at time t."""
        times, poses = self.times, self.poses
        if t <= times[0] or t >= times[-1]:
            return (poses[0] if t <= times[0] else poses[-1]).copy(), np.zeros(N_POSE), np.zeros(
                N_POSE)
        i = int(np.searchsorted(times, t, side="right")) - 1
        duration = times[i + 1] - times[i]
        s, sd, sdd = _smoothstep((t - times[i]) / duration)
        delta = poses[i + 1] - poses[i]
        return poses[i] + s * delta, (sd / duration) * delta, (sdd / duration ** 2) * delta

    def sample(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(poses, rates, accelerations), each (len(ts), n), at the times ts."""
        ts = np.asarray(ts, dtype=float).reshape(-1)
        times, poses = self.times, self.poses
        q = np.empty((ts.size, N_POSE))
        qd = np.zeros((ts.size, N_POSE))
        qdd = np.zeros((ts.size, N_POSE))
        before, after = ts <= times[0], ts >= times[-1]
        q[before], q[after] = poses[0], poses[-1]
        inside = ~(before | after)
        if np.any(inside):
            t = ts[inside]
            i = np.searchsorted(times, t, side="right") - 1
            duration = (times[i + 1] - times[i])[:, None]
            s, sd, sdd = _smoothstep((t[:, None] - times[i][:, None]) / duration)
            delta = poses[i + 1] - poses[i]
            q[inside] = poses[i] + s * delta
            qd[inside] = sd / duration * delta
            qdd[inside] = sdd / duration ** 2 * delta
        return q, qd, qdd

    def sample_times(self, step: float = SPEED_SAMPLE_STEP) -> np.ndarray:
        """Every `step` from the first keyframe to the last, with each stroke's midpoint."""
        if self.times.size == 1:
            return self.times.copy()
        grid = np.arange(self.times[0], self.times[-1], step)
        middles = (self.times[:-1] + self.times[1:]) / 2
        return np.unique(np.concatenate([grid, middles, self.times[-1:]]))

    def peak_speed(self, body: SeatedBody, step: float = SPEED_SAMPLE_STEP) -> float:
        """The largest speed (m/s) of any end of any part's segment over the motion, sampled
        every `step` seconds and at each stroke's midpoint."""
        q, qd, _ = self.sample(self.sample_times(step))
        return float(np.max(body.endpoint_speeds(q, qd)))

    def peak_accelerations(self, body: SeatedBody, step: float = SPEED_SAMPLE_STEP
                           ) -> np.ndarray:
        """Per part of `body` (its `parts` order), the largest acceleration (m/s²) of either
        end of its segment over the motion, sampled as `peak_speed`."""
        peak = np.zeros(len(body.parts))
        for pose, rate, acceleration in zip(*self.sample(self.sample_times(step)), strict=True):
            rows = body.segments(pose, rate, acceleration)
            peak = np.maximum(peak, np.maximum(np.linalg.norm(rows[:, 12:15], axis=1),
                                               np.linalg.norm(rows[:, 15:18], axis=1)))
        return peak


#: Ranges (degrees) of the random motion's keyframes: a seated person's comfortable motions,
#: within the normal active ranges of motion of the joints (e.g. AAOS, "Joint Motion: Method of
#: Measuring and Recording", 1965). Elbow: the anatomical angle is 90° + elbow_flexion.
RANDOM_RANGES_DEG: dict[str, tuple[float, float]] = {
    "lean": (0.0, 25.0),                       # forward from the backrest
    "head_yaw": (-60.0, 60.0),                 # right (−) to left (+)
    "head_pitch": (-20.0, 30.0),               # up (−) to down (+)
    "shoulder_flexion_right": (0.0, 90.0),
    "shoulder_abduction_right": (-15.0, 45.0),
    "shoulder_rotation_right": (-30.0, 60.0),  # external (−) to internal (+)
    "elbow_flexion_right": (-60.0, 45.0),      # anatomical 30° to 135°
    "shoulder_flexion_left": (0.0, 90.0),
    "shoulder_abduction_left": (-15.0, 45.0),
    "shoulder_rotation_left": (-30.0, 60.0),
    "elbow_flexion_left": (-60.0, 45.0),
}
RANDOM_KEYFRAMES = (3, 6)                  # random poses, besides the neutral start and end
RANDOM_STROKE_S = (0.8, 2.0)               # a stroke's duration before the speed bound
RANDOM_HOLD_S = (0.0, 0.8)                 # the hold at each random pose


def _pose(**degrees: float) -> np.ndarray:
    pose = np.zeros(N_POSE)
    for name, value in degrees.items():
        pose[POSE_NAMES.index(name)] = np.radians(value)
    return pose


#: Scripted keyframes: (duration of the stroke to the pose (s), pose), after a neutral start.
NEUTRAL = _pose()
LEAN_TO_SPOON = ((1.2, _pose(lean=22.0, head_pitch=10.0)), (1.5, _pose(lean=22.0, head_pitch=10.0)),
                 (1.2, NEUTRAL))
#: head_yaw is positive to the person's left: first 45° to the right and 20° down (a look at
#: the bowl), then 30° to the left. The head's capsule lies on the yaw axis, so the turn
#: alone moves no surface; the nod does.
LOOK_RIGHT_DOWN = _pose(head_yaw=-45.0, head_pitch=20.0)
TURN_HEAD = ((1.0, LOOK_RIGHT_DOWN), (1.0, LOOK_RIGHT_DOWN), (1.0, NEUTRAL),
             (1.0, _pose(head_yaw=30.0)), (1.0, _pose(head_yaw=30.0)), (1.0, NEUTRAL))
#: The right hand to the face, as to wipe the mouth: the arm raised forward, turned in, the
#: elbow at 130°; the palm's capsule then touches the mouth (P5 to P95).
HAND_AT_FACE = _pose(shoulder_flexion_right=75.0, shoulder_abduction_right=-5.0,
                     shoulder_rotation_right=50.0, elbow_flexion_right=40.0)
RAISE_HAND = ((1.7, HAND_AT_FACE), (1.0, HAND_AT_FACE), (1.7, NEUTRAL))

#: A nod: the head 15° down (our choice of amplitude) and up again, twice, each stroke 0.5 s
#: (a 1 Hz cycle, in Hale et al.'s 0.2-1.1 Hz band of head motion; see the module).
NOD_DOWN = _pose(head_pitch=15.0)
NOD = ((0.5, NOD_DOWN), (0.5, NEUTRAL), (0.5, NOD_DOWN), (0.5, NEUTRAL))


def _left_arm(flexion: float, abduction: float, rotation: float, elbow: float,
              **others: float) -> np.ndarray:
    return _pose(shoulder_flexion_left=flexion, shoulder_abduction_left=abduction,
                 shoulder_rotation_left=rotation, elbow_flexion_left=elbow, **others)


#: The cup stands on the table beside his LEFT hand, as the bowl does beside his right: the
#: right side is the spoon's (the bowl, the spoon's path from it to the mouth), so the
#: drinking arm does not reach across it, and the meal moves the left arm too (raise_hand and
#: wipe_mouth move the right). Our choice of place: the left hand forward and out, its
#: fingertip about 0.12 m ahead of and 0.18 m left of its neutral place, at the neutral hand's
#: height (P50: 0.52 m ahead of the hips, 0.38 m to the left, 0.27 m above the seat).
CUP_AT_TABLE = _left_arm(25.0, 13.0, -10.0, -31.0)
#: The cup at the lips: the arm raised forward 50°, the elbow flexed to 136° and turned in,
#: the hand capsule (hand and cup) in front of the mouth, its end 3 to 4.5 cm from the mouth
#: (P5 to P95), the head tilted back 10° to drink (our choice of pose).
DRINKING = _left_arm(50.0, -10.0, 45.0, 46.0, head_pitch=-10.0)
#: The drinking task's phases (de los Reyes-Guzmán et al. 2010, see the module): reaching 1.0 s
#: (1.04 s), a 0.3 s grasp (ours: their reaching phase includes it), forward transport 1.8 s,
#: drinking 1.4 s (1.37 s), back transport 1.8 s, a 0.3 s release (ours), returning 1.3 s
#: (1.28 s). Transport: their 0.91 s and 1.42 s would take the hand capsule's end (the cup's
#: rim: the model's hand turns with the forearm, having no wrist, and its end travels 0.7 m
#: from the table to the lips) to 1.8 and 1.2 m/s, over the default bound; at 1.8 s (our
#: choice) it peaks at 0.92 m/s (P50) while the wrist, where a study's hand marker sits,
#: peaks at 0.62 m/s, near their 0.69 m/s.
REACH_CUP = ((1.0, CUP_AT_TABLE), (0.3, CUP_AT_TABLE), (1.8, DRINKING), (1.4, DRINKING),
             (1.8, CUP_AT_TABLE), (0.3, CUP_AT_TABLE), (1.3, NEUTRAL))


def _right_arm(flexion: float, abduction: float, rotation: float, elbow: float) -> np.ndarray:
    return _pose(shoulder_flexion_right=flexion, shoulder_abduction_right=abduction,
                 shoulder_rotation_right=rotation, elbow_flexion_right=elbow)


#: The wipe: the hand's point nearest the mouth sweeps from 1 to 2 cm to his right of the
#: mouth (WIPE_RIGHT: less internal rotation and abduction than HAND_AT_FACE) to 3 cm to his
#: left (WIPE_LEFT: more rotation, less abduction), the hand capsule's surface within 2.5 cm of
#: the mouth throughout, P5 to P95 (our choice of stroke).
WIPE_LEFT = _right_arm(75.0, -10.0, 58.0, 40.0)
WIPE_RIGHT = _right_arm(75.0, -15.0, 40.0, 40.0)
#: The hand to the face and back as raise_hand (1.7 s each way), three wipe strokes of 0.5 s
#: between two of 0.3 s (a 1 Hz back-and-forth: our choice, no study timed it).
WIPE_MOUTH = ((1.7, HAND_AT_FACE), (0.3, WIPE_LEFT), (0.5, WIPE_RIGHT), (0.5, WIPE_LEFT),
              (0.3, HAND_AT_FACE), (1.7, NEUTRAL))

#: Shifting in the seat. The body has no seat translation (its hips are fixed on the seat), so
#: the shift is what the pose can show of it: the trunk forward 15° with the head up 10° (the
#: eyes nearly level), both upper arms back 5° and the elbows at 100°, turned in 10°, so the
#: hands lie on the thighs (within 1 cm, P5 to P95) as if pushing the weight off the seat;
#: held; then back upright, the hands back on their armrests, with a small nod (8° down) as he
#: settles, and the head up again. Poses and times are our choice (1 s strokes, as turn_head's).
SEAT_PUSH = _pose(lean=15.0, head_pitch=-10.0,
                  shoulder_flexion_right=-5.0, shoulder_rotation_right=10.0,
                  elbow_flexion_right=10.0,
                  shoulder_flexion_left=-5.0, shoulder_rotation_left=10.0,
                  elbow_flexion_left=10.0)
SEAT_SETTLE = _pose(head_pitch=8.0)
SHIFT_SEAT = ((1.0, SEAT_PUSH), (0.6, SEAT_PUSH), (1.0, SEAT_SETTLE), (0.8, NEUTRAL))

#: The scripted motions' strokes.
SCRIPTED: dict[MotionKind, tuple] = {
    MotionKind.LEAN_TO_SPOON: LEAN_TO_SPOON, MotionKind.TURN_HEAD: TURN_HEAD,
    MotionKind.RAISE_HAND: RAISE_HAND, MotionKind.NOD: NOD, MotionKind.REACH_CUP: REACH_CUP,
    MotionKind.WIPE_MOUTH: WIPE_MOUTH, MotionKind.SHIFT_SEAT: SHIFT_SEAT}

#: The meal's everyday motions, its count of them and the neutral rests between them (s):
#: our choices.
MEAL_KINDS = (MotionKind.NOD, MotionKind.REACH_CUP, MotionKind.WIPE_MOUTH, MotionKind.SHIFT_SEAT,
              MotionKind.LEAN_TO_SPOON, MotionKind.TURN_HEAD, MotionKind.RAISE_HAND)
MEAL_COUNT = (1, 3)
MEAL_REST_S = (0.5, 3.0)


def _scripted(start_time: float, strokes) -> KeyframeMotion:
    times, poses = [start_time], [NEUTRAL]
    for duration, pose in strokes:
        times.append(times[-1] + duration)
        poses.append(pose)
    return KeyframeMotion(np.array(times), np.array(poses))


def _stroke_time(body: SeatedBody, start: np.ndarray, end: np.ndarray, max_speed: float) -> float:
    """The shortest duration of the minimum-jerk stroke start → end whose part ends stay at or
    under max_speed: speeds scale as 1/duration, so the peak at duration 1 s over max_speed."""
    tau = np.linspace(0.0, 1.0, 201)
    s, sd, _ = _smoothstep(tau)
    delta = end - start
    speeds = body.endpoint_speeds(start + s[:, None] * delta, sd[:, None] * delta)
    return float(np.max(speeds)) / max_speed


def _random(body: SeatedBody, start_time: float, seed: int, max_speed: float) -> KeyframeMotion:
    """Neutral, then 3 to 6 poses drawn uniformly in RANDOM_RANGES_DEG, each held a while, then
    neutral again; each stroke lasts a drawn time or, if longer, the least that keeps the bound."""
    rng = np.random.default_rng(seed)
    lo = np.radians([RANDOM_RANGES_DEG[n][0] for n in POSE_NAMES])
    hi = np.radians([RANDOM_RANGES_DEG[n][1] for n in POSE_NAMES])
    count = int(rng.integers(RANDOM_KEYFRAMES[0], RANDOM_KEYFRAMES[1] + 1))
    targets = [rng.uniform(lo, hi) for _ in range(count)] + [NEUTRAL]
    moves, holds, previous = [], [], NEUTRAL
    for target in targets:
        moves.append(max(rng.uniform(*RANDOM_STROKE_S),
                         1.02 * _stroke_time(body, previous, target, max_speed)))
        holds.append(rng.uniform(*RANDOM_HOLD_S))
        previous = target
    holds[-1] = 0.0  # the final neutral pose holds for ever anyway

    def build(stretched_moves: list[float]) -> KeyframeMotion:
        strokes = []
        for move, hold, target in zip(stretched_moves, holds, targets, strict=True):
            strokes.append((move, target))
            if hold > 0:
                strokes.append((hold, target))
        return _scripted(start_time, strokes)

    # the fine sampling may find a peak the stroke's 201 samples missed: then the moves stretch
    return _slowed(body, moves, build, max_speed, "the random motion")[0]


def _slowed(body: SeatedBody, durations: list[float], build, max_speed: float,
            what: str) -> tuple[KeyframeMotion, list[float]]:
    """(build(durations), durations) with `durations` stretched, each by 1 % more than the
    motion's peak part-end speed over max_speed (speeds scale as 1/duration), until the
    motion keeps max_speed."""
    for _ in range(20):
        motion = build(durations)
        peak = motion.peak_speed(body)
        if peak <= max_speed:
            return motion, durations
        durations = [duration * 1.01 * peak / max_speed for duration in durations]
    raise RuntimeError(f"could not keep {what} under the speed bound")


def _stretched(body: SeatedBody, strokes, max_speed: float):
    """`strokes` with their durations stretched until the motion's part ends keep max_speed
    (not at all if they do); the poses are kept."""
    poses = [pose for _, pose in strokes]
    _, durations = _slowed(body, [duration for duration, _ in strokes],
                           lambda scaled: _scripted(0.0, tuple(zip(scaled, poses))), max_speed,
                           "a meal motion")
    return tuple(zip(durations, poses))


def _meal(body: SeatedBody, start_time: float, seed: int,
          max_speed: float) -> tuple[list[tuple[str, float]], KeyframeMotion]:
    """The meal's plan [(kind, start time)] and its motion: MEAL_COUNT motions drawn from
    MEAL_KINDS without repetition, the first at start_time, each after a neutral rest drawn in
    MEAL_REST_S; a motion over max_speed has its strokes stretched in time until it keeps it."""
    rng = np.random.default_rng(seed)
    count = int(rng.integers(MEAL_COUNT[0], MEAL_COUNT[1] + 1))
    kinds = [MEAL_KINDS[i] for i in rng.choice(len(MEAL_KINDS), size=count, replace=False)]
    rests = [float(r) for r in rng.uniform(*MEAL_REST_S, size=count - 1)]
    items = [_stretched(body, SCRIPTED[kind], max_speed) for kind in kinds]
    firsts, position = [], 0  # the keyframe each motion starts from
    for k, item in enumerate(items):
        position += k > 0  # after a rest
        firsts.append(position)
        position += len(item)

    def build(durations: list[float]) -> KeyframeMotion:
        strokes, taken = [], 0
        for k, item in enumerate(items):
            if k > 0:
                strokes.append((rests[k - 1], NEUTRAL))  # a rest: a hold at the neutral pose
            strokes += [(duration, pose) for duration, (_, pose) in
                        zip(durations[taken:taken + len(item)], item, strict=True)]
            taken += len(item)
        return _scripted(start_time, strokes)

    # the whole motion's sampling grid may find a peak the items' own grids missed
    motion, _ = _slowed(body, [duration for item in items for duration, _ in item], build,
                        max_speed, "the meal motion")
    return [(kind.value, float(motion.times[i]))
            for kind, i in zip(kinds, firsts, strict=True)], motion


def meal_plan(start_time: float, seed: int, max_speed: float,
              body: SeatedBody) -> list[tuple[str, float]]:
    """The everyday motions of the meal motion of (body, start_time, seed, max_speed), in order,
    as (MotionKind value, start time (s)): the motion leaves the neutral pose at each start
    and is back in it before the next. make_motion(MotionKind.MEAL, ...) is built from the same
    plan. The start times depend on body and max_speed only where a motion had to be slowed."""
    if not max_speed > 0:
        raise ValueError(f"max_speed must be positive, got {max_speed}")
    return _meal(body, float(start_time), int(seed), float(max_speed))[0]


def make_motion(kind: MotionKind, start_time: float, seed: int, max_speed: float,
                body: SeatedBody) -> KeyframeMotion:
    """The motion `kind` of `body`, from the neutral pose at `start_time`; all part ends stay at
    or under `max_speed` (m/s). Raises ValueError if a scripted motion would go faster (a random
    or a meal motion slows down instead)."""
    kind = MotionKind(kind)
    if not max_speed > 0:
        raise ValueError(f"max_speed must be positive, got {max_speed}")
    if kind is MotionKind.STILL:
        return KeyframeMotion(np.array([float(start_time)]), NEUTRAL[None, :].copy())
    if kind is MotionKind.RANDOM:
        return _random(body, float(start_time), int(seed), float(max_speed))
    if kind is MotionKind.MEAL:
        return _meal(body, float(start_time), int(seed), float(max_speed))[1]
    motion = _scripted(float(start_time), SCRIPTED[kind])
    peak = motion.peak_speed(body)
    if peak > max_speed:
        raise ValueError(f"the {kind.value} motion reaches {peak:.3f} m/s, over max_speed "
                         f"{max_speed} m/s")
    return motion
