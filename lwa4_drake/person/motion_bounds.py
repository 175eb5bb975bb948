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
durations. It does not cover the adversarial `random` motion, whose strokes are drawn
(perception.part_bounds: uniform keeps perception.max_acceleration for every part there).
tests/test_perception.py recomputes the envelope and holds the table to it.
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.person.anthropometry import Percentile, dimensions
from lwa4_drake.person.body import PART_NAMES, SeatedBody
from lwa4_drake.person.motions import MEAL_KINDS, SCRIPTED, _scripted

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


def everyday_envelope(step: float = 1e-3) -> dict[str, float]:
    """The largest acceleration (m/s²) of either end of each part's segment over the everyday
    motions at their own durations, every `step` s, for every percentile (seconds to compute:
    the test's, not the run's)."""
    peak = np.zeros(len(PART_NAMES))
    for percentile in Percentile:
        body = SeatedBody(dimensions(percentile), np.zeros(3), 0.0)
        for kind in MEAL_KINDS:
            motion = _scripted(0.0, SCRIPTED[kind])
            poses, rates, accelerations = motion.sample(motion.sample_times(step))
            for pose, rate, acceleration in zip(poses, rates, accelerations, strict=True):
                rows = body.segments(pose, rate, acceleration)
                ends = np.maximum(np.linalg.norm(rows[:, 12:15], axis=1),
                                  np.linalg.norm(rows[:, 15:18], axis=1))
                peak = np.maximum(peak, ends)
    return dict(zip(PART_NAMES, (float(a) for a in peak), strict=True))


def part_accelerations(names: list[str], everyday: bool, uniform: float) -> np.ndarray:
    """Each named part's acceleration bound (m/s²): the everyday table, or `uniform` for all."""
    if not everyday:
        return np.full(len(names), float(uniform))
    return np.array([EVERYDAY_ACCELERATION_M_S2[name] for name in names])
