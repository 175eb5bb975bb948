"""What each body part's motion can do: the acceleration bound the tracker's margin assumes.

A camera's tracker bounds its error by the accelerations the tracked point may have
(perception/tracker.py). One bound for every part is sized for the fastest, a hand: it makes
the head's margin as large as a swinging hand's, where a head waiting for a bite moves
little. So each part gets its own bound: the largest acceleration that any point of it
reaches in the everyday motions of a meal (person/motions.py, MEAL_KINDS: nodding, drinking
from a cup, wiping the mouth, shifting in the seat, leaning to the spoon, turning the head,
raising a hand), for every percentile of the body, rounded up with EVERYDAY_HEADROOM.

Why the segment's ends suffice: a part's surface is the set of points within its radius of
its segment, and every point of the segment is a fixed convex combination of the two ends,
so its acceleration is the same combination of theirs and never larger than the larger end's.
The table holds for any person.max_speed: a slower bound stretches the strokes in time, which
only lowers their accelerations (person/motions.py), and a faster one keeps their own
durations. tests/test_perception.py recomputes the envelope and holds the table to it.

The adversarial `random` motion (person/motions.py: three to six poses drawn in the joints'
ranges, strokes of 0.8-2 s stretched to the speed bound) has no envelope that a finite set
of draws proves. Its table is the envelope of 200 draws (seeds 1000-1199, every percentile,
at ISO 13855's 1.6 m/s, the family's fastest: a slower bound stretches the strokes) with
RANDOM_HEADROOM; a test holds fresh draws within it. The hands reach some 7.7 m/s² there,
twice the everyday motions' 3.5 and past the 3 m/s² one bound for every part assumed.
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.person.anthropometry import Percentile, dimensions
from lwa4_drake.person.body import PART_NAMES, SeatedBody
from lwa4_drake.person.motions import (
    ISO_13855_APPROACH_SPEED_M_S,
    MEAL_KINDS,
    SCRIPTED,
    MotionKind,
    _scripted,
    make_motion,
)

#: The table's headroom over the envelope (our choice: the envelope is sampled every 1 ms).
EVERYDAY_HEADROOM = 1.05

#: The largest acceleration (m/s²) of any point of each part in the everyday motions (module
#: docstring), left and right alike: the envelope × EVERYDAY_HEADROOM, rounded up to 0.05.
#: Envelope (m/s²): cranium 1.302, face 1.308, nose 1.188, jaw 1.051, neck 1.040, torso
#: 0.632, shoulders 0.852, upper arm 1.987, forearm 2.761, hand 3.522 (the right side's: the
#: wipe and the raised hand), thighs 0.
EVERYDAY_ACCELERATION_M_S2 = {
    "head": 1.4, "face": 1.4, "nose": 1.25, "jaw": 1.15, "neck": 1.1, "torso": 0.7,
    "shoulders": 0.9,
    "upper_arm_left": 2.1, "upper_arm_right": 2.1, "forearm_left": 2.9, "forearm_right": 2.9,
    "hand_left": 3.7, "hand_right": 3.7, "thigh_left": 0.0, "thigh_right": 0.0,
}


#: The random motion's table's headroom over its 200 draws' envelope (our choice).
RANDOM_HEADROOM = 1.2

#: The largest acceleration (m/s²) of any point of each part in 200 draws of the random motion
#: (module docstring) × RANDOM_HEADROOM, rounded up to 0.1, left and right alike. Envelope
#: (m/s²): cranium 2.890, face 2.885, nose 2.564, jaw 2.383, neck 2.164, torso 1.314,
#: shoulders 1.771, upper arm 4.886, forearm 5.588, hand 7.721, thighs 0.
RANDOM_ACCELERATION_M_S2 = {
    "head": 3.5, "face": 3.5, "nose": 3.1, "jaw": 2.9, "neck": 2.6, "torso": 1.6,
    "shoulders": 2.2, "upper_arm_left": 5.9, "upper_arm_right": 5.9, "forearm_left": 6.8,
    "forearm_right": 6.8, "hand_left": 9.3, "hand_right": 9.3, "thigh_left": 0.0,
    "thigh_right": 0.0,
}


def everyday_envelope(step: float = 1e-3) -> dict[str, float]:
    """The largest acceleration (m/s²) of either end of each part's segment over the everyday
    motions at their own durations, every `step` s, for every percentile (seconds to compute:
    the test's, not the run's)."""
    return _envelope(lambda body: [_scripted(0.0, SCRIPTED[kind]) for kind in MEAL_KINDS],
                     step)


def random_envelope(seeds: range, max_speed: float = ISO_13855_APPROACH_SPEED_M_S,
                    step: float = 2e-3) -> dict[str, float]:
    """The same over the random motions of `seeds` at `max_speed` (m/s)."""
    return _envelope(lambda body: [make_motion(MotionKind.RANDOM, 0.0, seed, max_speed, body)
                                   for seed in seeds], step)


def _envelope(motions, step: float) -> dict[str, float]:
    """Per part, the largest acceleration of either end of its segment over motions(body), for
    every percentile's body, sampled every `step` s."""
    peak = np.zeros(len(PART_NAMES))
    for percentile in Percentile:
        body = SeatedBody(dimensions(percentile), np.zeros(3), 0.0)
        for motion in motions(body):
            peak = np.maximum(peak, motion.peak_accelerations(body, step))
    return dict(zip(PART_NAMES, (float(a) for a in peak), strict=True))


#: The tables by perception.part_bounds.
TABLES = {"everyday": EVERYDAY_ACCELERATION_M_S2, "random": RANDOM_ACCELERATION_M_S2}


def part_accelerations(names: list[str], bounds: str, uniform: float) -> np.ndarray:
    """Each named part's acceleration bound (m/s²): the table `bounds` ("everyday", "random"),
    or `uniform` for every part ("uniform")."""
    if bounds not in TABLES:
        return np.full(len(names), float(uniform))
    return np.array([TABLES[bounds][name] for name in names])
