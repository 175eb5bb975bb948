"""The head where the face is: a cranium, a face, a nose and a jaw, as capsules.

One capsule about the head's axis (radius half the head length) puts the surface at the
glabella all round: 20 mm wide of the head's breadth on each side, 12-14 mm in front of the
chin and the mouth's corners, and 18 mm behind the tip of the nose, which stood outside it.
A spoon must come near the lips and nowhere else, so the head is four parts on the head's body
(frame: origin at the head joint on the trunk's axis at mouth height, x forward, z up):

* cranium ("head"): a capsule along x of radius head breadth / 2, from glabella to occiput
  (its length head length − breadth), its top at the vertex: Pheasant's N = 26, 27, 8;
* "face", "nose" and "jaw": capsules fitted to a generic adult face, placed from the lips'
  centre at (head length / 2, 0, 0) (the glabella's depth: the lips lie within 2 mm of its
  vertical in that face), scaled with the head length for the 5th and 95th percentiles.

The generic face is the 68-landmark 3D face model (Multi-PIE markup, the outer eye corners
90 mm apart, metres) that appearance-based gaze estimators fit to images (the MPIIGaze
models); its landmarks are in tests/data/face_landmarks_68.csv. The three parts were fitted
(our fit, differential evolution) to contain every landmark while standing off those
around the mouth (the lips 48-67, the nose's base 31-35, the chin and lower jaw 5-11) as
little as can be: at most 4.4 mm, 2.1 mm on average, every other landmark within 12 mm.
The mouth is the model's surface straight ahead of the lips' centre (3.7 mm ahead of it),
so a spoon's standoff is measured from the surface the control keeps it from
(tests/test_person.py holds the model to the landmarks).
"""

from __future__ import annotations

import numpy as np

#: The head length the face's parts were fitted at (m): Pheasant's 50th percentile, N = 26.
FITTED_HEAD_LENGTH_M = 0.195
#: The face's parts at that head length: (start, end, radius) in the head's frame, relative to
#: the lips' centre (m; the fit of the module docstring).
FACE_PARTS_AT_LIPS = {
    "face": ((-0.1106, 0.0, -0.0227), (-0.0645, 0.0, 0.1134), 0.0752),
    "nose": ((0.0014, 0.0, 0.0415), (-0.0236, 0.0, 0.0592), 0.0223),
    "jaw": ((-0.0565, 0.0, -0.0377), (-0.0267, 0.0, 0.0010), 0.0306),
}
#: The head's parts, the cranium first.
HEAD_PARTS = ("head", "face", "nose", "jaw")


def head_parts(head_length: float, head_breadth: float, vertex_above_mouth: float
               ) -> dict[str, tuple[np.ndarray, np.ndarray, float]]:
    """Each head part's (start, end, radius) in the head's frame (module docstring): the
    cranium from the head's length and breadth and the vertex's height above the mouth, the
    face's parts scaled by head_length / FITTED_HEAD_LENGTH_M about the lips' centre."""
    radius = head_breadth / 2
    half = (head_length - head_breadth) / 2
    centre = vertex_above_mouth - radius
    parts = {"head": (np.array([-half, 0.0, centre]), np.array([half, 0.0, centre]), radius)}
    scale = head_length / FITTED_HEAD_LENGTH_M
    lips = np.array([head_length / 2, 0.0, 0.0])
    for name, (start, end, r) in FACE_PARTS_AT_LIPS.items():
        parts[name] = (lips + scale * np.array(start), lips + scale * np.array(end), scale * r)
    return parts


def surface_depth(points: np.ndarray, parts: dict[str, tuple[np.ndarray, np.ndarray, float]]
                  ) -> np.ndarray:
    """How far inside the head's surface each point (k, 3) lies (m; negative: outside it):
    max over the parts of radius − distance to its segment."""
    depth = np.full(len(points), -np.inf)
    for start, end, radius in parts.values():
        axis = end - start
        t = np.clip((points - start) @ axis / max(axis @ axis, 1e-300), 0.0, 1.0)
        distance = np.linalg.norm(points - (start + t[:, None] * axis), axis=1)
        depth = np.maximum(depth, radius - distance)
    return depth


def mouth_on_surface(head_length: float,
                     parts: dict[str, tuple[np.ndarray, np.ndarray, float]]) -> float:
    """x of the surface straight ahead of the lips' centre (head_length / 2, 0, 0) (m)."""
    inside, outside = head_length / 2, head_length  # the lips are inside, a head length out not
    for _ in range(60):  # bisection to well below a micrometre
        middle = (inside + outside) / 2
        if surface_depth(np.array([[middle, 0.0, 0.0]]), parts)[0] >= 0.0:
            inside = middle
        else:
            outside = middle
    return inside
