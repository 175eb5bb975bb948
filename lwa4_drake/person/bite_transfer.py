"""Outside-mouth bite transfer: the spoon holds still in front of the lips, and the person
leans in and takes the bite.

Feeding practice (SPEC §14): the arm brings the food to a standoff in front of the mouth
and holds it there; the person closes the last gap (ADA: "arrived" within 7.5 mm of the
standoff point; Obi and Bestic: a fixed spot the person moves to). Here:

* The spoon has arrived when the tool point is within SPOON_ARRIVAL_M of the standoff
  point of the mouth where it is (person.spoon_standoff along the face's forward
  direction) and the mouth is slower than MOUTH_STILL_M_S (`spoon_arrived`).
  results/serving_metrics.py calls that the bite delivered.
* With person.take_bite, once the spoon has arrived and stayed so for `dwell` seconds while
  his own motion is at rest (a hold or a rest between two motions of his meal), the person
  leans in (`lean_in` s), holds the lean (`hold` s) and withdraws (`withdraw` s), each
  stroke minimum-jerk (person/motions.py). The lean brings the mouth forward by the
  standoff: the trunk leans by α and the head pitches up by α, so the face keeps its
  direction (`bite_lean`). His own motion pauses meanwhile (`own_time`) and goes on after
  it, so the lean's accelerations never add to his other motions': each part's bound
  (person/motion_bounds.py) covers the one or the other, and `check_lean` holds the lean
  within it.

Nothing makes the arm wait for him: the path holds the spoon at its end until its return,
and the safety filter keeps the tool's capsule person.tool_head_clearance from the head, so
the tool gives way to the approaching face (control/safety/). When he begins to withdraw,
the food is off the spoon: PersonMotion's `bite_taken` output stands for the arm's
force-torque sensor that feels it (ADA: 1 N; FEAST: 0.1 N·m), and a scaled path with a way
back comes back at once (control/path_scaling.py): the spoon does not return to his face
after the bite. (Over LCM the controller's person is the tracked skeleton, who takes no bite:
there the path waits `return_after` as before.) A contact the leaning face makes with the
tool is intended and person-caused (person/contact_monitor.py), judged
against the face's quasi-static force (ISO/TS 15066 Table A.2: 65 N).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lwa4_drake.person.body import POSE_NAMES, SeatedBody
from lwa4_drake.person.motions import KeyframeMotion

#: The spoon has arrived within this distance (m) of the standoff point (ADA's 7.5 mm).
SPOON_ARRIVAL_M = 7.5e-3
#: The mouth counts as still below this speed (m/s).
MOUTH_STILL_M_S = 0.02
#: How often (s) the person looks whether the spoon has arrived.
CHECK_PERIOD_S = 0.01
#: The largest lean (rad) that `bite_lean` searches.
MAX_LEAN_RAD = np.radians(30.0)
#: His own motion is at rest when no pose rate exceeds this (rad/s): a hold is exactly still.
REST_RATE_RAD_S = 1e-12

_LEAN, _PITCH = POSE_NAMES.index("lean"), POSE_NAMES.index("head_pitch")


@dataclass(frozen=True)
class TakeBite:
    """The take_bite strokes' durations (s) and how far the mouth comes forward (m)."""

    dwell: float
    lean_in: float
    hold: float
    withdraw: float
    depth: float

    @property
    def withdrawal(self) -> float:
        """From the lean's start to the withdrawal's, when the food is off the spoon (s)."""
        return self.lean_in + self.hold

    @property
    def duration(self) -> float:
        """From the lean's start to the end of the withdrawal (s)."""
        return self.lean_in + self.hold + self.withdraw


def own_time(t: float, began: float, duration: float) -> float:
    """The time of the person's own motion at t: it pauses from `began` for `duration` s (the
    bite) and goes on after it; t itself before (or with no bite, began = NaN)."""
    if not np.isfinite(began) or t <= began:
        return t
    return began if t <= began + duration else t - duration


def at_rest(rate: np.ndarray) -> bool:
    """No pose rate above REST_RATE_RAD_S."""
    return bool(np.max(np.abs(rate)) <= REST_RATE_RAD_S)


def standoff_point(body: SeatedBody, pose: np.ndarray, standoff: float) -> np.ndarray:
    """The point `standoff` (m) in front of the mouth of `pose`, along the face's direction."""
    return body.mouth_point(pose) + standoff * body.facing(pose)


def spoon_arrived(body: SeatedBody, pose: np.ndarray, rate: np.ndarray, standoff: float,
                  tool_point: np.ndarray) -> bool:
    """The tool point within SPOON_ARRIVAL_M of the mouth's standoff point, the mouth still
    (module docstring)."""
    mouth_speed = np.linalg.norm(body.mouth_state(pose, rate, np.zeros_like(pose))[1])
    return bool(np.linalg.norm(tool_point - standoff_point(body, pose, standoff))
                <= SPOON_ARRIVAL_M and mouth_speed <= MOUTH_STILL_M_S)


def bite_lean(body: SeatedBody, depth: float) -> np.ndarray:
    """The pose offset that brings the neutral mouth `depth` (m) forward along the face's
    direction: lean α, head pitch −α (the face keeps its direction), α by bisection."""
    neutral = np.zeros(len(POSE_NAMES))
    mouth, forward = body.mouth_point(neutral), body.facing(neutral)

    def offset(alpha: float) -> np.ndarray:
        pose = neutral.copy()
        pose[_LEAN], pose[_PITCH] = alpha, -alpha
        return pose

    def reach(alpha: float) -> float:
        return float((body.mouth_point(offset(alpha)) - mouth) @ forward)

    if not 0.0 <= depth <= reach(MAX_LEAN_RAD):
        raise ValueError(f"a lean of up to {np.degrees(MAX_LEAN_RAD):.0f} deg brings the mouth "
                         f"{reach(MAX_LEAN_RAD):.3f} m forward, not {depth:.3f} m")
    low, high = 0.0, MAX_LEAN_RAD
    for _ in range(50):
        middle = (low + high) / 2
        low, high = (middle, high) if reach(middle) < depth else (low, middle)
    return offset((low + high) / 2)


def take_bite_motion(body: SeatedBody, bite: TakeBite, start: float) -> KeyframeMotion:
    """The lean in, the hold and the withdrawal from `start` (s), as a pose offset."""
    lean = bite_lean(body, bite.depth)
    zero = np.zeros_like(lean)
    times = start + np.cumsum([0.0, bite.lean_in, bite.hold, bite.withdraw])
    return KeyframeMotion(times, np.array([zero, lean, lean, zero]))


def check_lean(body: SeatedBody, bite: TakeBite, max_speed: float,
               bounds: dict[str, float]) -> None:
    """ValueError unless every part's end keeps `max_speed` (m/s) and its bound in `bounds`
    (m/s², by part) through the lean, sampled every 5 ms."""
    motion = take_bite_motion(body, bite, 0.0)
    peak_speed = motion.peak_speed(body, 5e-3)
    if peak_speed > max_speed:
        raise ValueError(f"the lean reaches {peak_speed:.3f} m/s, over max_speed {max_speed} "
                         "m/s: lengthen lean_in and withdraw")
    peak = dict(zip((part.name for part in body.parts), motion.peak_accelerations(body, 5e-3),
                    strict=True))
    over = [name for name, value in peak.items() if value > bounds[name]]
    if over:
        name = max(over, key=lambda n: peak[n] / bounds[n])
        raise ValueError(f"the lean accelerates the {name} at {peak[name]:.2f} m/s², over its "
                         f"everyday bound {bounds[name]} (person/motion_bounds.py): lengthen "
                         "lean_in and withdraw")
