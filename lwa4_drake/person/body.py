"""A seated person as capsules on a tree of revolute joints, placed from the body dimensions.

Seat frame S: origin on the seat surface, directly below the midpoint of the
two hip joints; x_S the direction the person faces, y_S to the person's left,
z_S up. In the world, S is the translation `seat_position` and the yaw
`seat_yaw` about the world's z (x_S = (cos yaw, sin yaw, 0)).

Placement rules (d = BodyDimensions, all at pose 0, heights above the seat):

* hip joints: at height thigh_thickness/2 (the thigh's axis, on the seat), at
  y = ±(hip_breadth/2 − thigh_thickness/2) (the thighs span the hip breadth);
* thighs: fixed on the seat, forward from the hip joints by thigh_length,
  radius thigh_thickness/2 (underside on the seat, top at thigh thickness);
* trunk: turns about the hip axis (y_S through the hip joints) by "lean";
  torso capsule on the vertical through the hip midpoint, radius
  chest_depth/2, its bottom cap on the seat, its top cap at sitting shoulder
  height; a "shoulders" capsule joins the shoulder joints, radius the arm's;
* shoulder joints: at the acromia, y = ±biacromial/2, sitting shoulder height;
* neck: from the trunk's axis at shoulder height up to the head joint, radius
  0.4 × head breadth (a modelling rule: the table has no neck girth);
* head joint: on the trunk's axis at mouth height; head yaw about the trunk's
  z there, then head pitch about the turned y;
* head: a cranium ("head"), a face, a nose and a jaw (person/head.py): the
  cranium's top at the vertex, its front at the glabella, head_length/2 ahead of
  the head joint; the face's parts fitted to a generic face about the lips'
  centre, at that depth and mouth height. The eyes are at sitting eye height,
  20 mm behind the glabella (Pheasant: the eyes lie about 20 mm behind it);
* mouth: mouth height = eye height − ⅔ (eye height − chin height) (a modelling
  rule after the classical thirds of the face: subnasale halfway from eyes to
  chin, the lips' line a third of the way from subnasale to chin); the mouth
  point is the head's surface straight ahead of the lips' centre;
* upper arm: from the shoulder joint down, length shoulder_elbow_length −
  forearm_radius (the elbow joint one forearm radius above the underside of
  the elbow, the table's end of that length); forearm from the elbow joint,
  forward at pose 0, length elbow_fingertip_length − forearm_radius −
  hand_length (the back of the elbow one radius behind the joint); hand:
  a capsule from the wrist on, its tip cap at the fingertip (length
  hand_length − hand_radius).

Pose coordinates (radians), 0 the neutral seated pose (upright, head ahead,
upper arms hanging, elbows at 90° with the forearms forward, thighs on the
seat), signs by the right-hand rule about the axes named:

* lean: trunk about y_S at the hips, positive forward;
* head_yaw: about the trunk's z, positive to the person's LEFT;
* head_pitch: about the turned head's y, positive down (a nod);
* shoulder_flexion_{side}: about −y of the trunk, positive raises the arm forward;
* shoulder_abduction_{side}: then about the flexed frame's x (+x left, −x
  right), positive raises the arm sideways, away from the body (at 90°
  flexion it swings the arm horizontally outward; negative, across the body);
* shoulder_rotation_{side}: then about the upper arm's long axis (z of the
  flexed, abducted frame: −z left, +z right), positive the internal rotation
  that swings the forearm towards the body's midline;
* elbow_flexion_{side}: about −y of the upper arm, positive raises the
  forearm: the anatomical elbow angle is 90° + elbow_flexion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lwa4_drake.person.anthropometry import BodyDimensions
from lwa4_drake.person.head import HEAD_PARTS, head_parts, mouth_on_surface
from lwa4_drake.person.kernels import (
    fixed_point_states,
    part_frames,
    peak_endpoint_speeds,
    segment_states,
)

PART_NAMES = (*HEAD_PARTS, "neck", "torso", "shoulders", "upper_arm_left", "upper_arm_right",
              "forearm_left", "forearm_right", "hand_left", "hand_right", "thigh_left",
              "thigh_right")

POSE_NAMES = ("lean", "head_yaw", "head_pitch",
              "shoulder_flexion_right", "shoulder_abduction_right", "shoulder_rotation_right",
              "elbow_flexion_right",
              "shoulder_flexion_left", "shoulder_abduction_left", "shoulder_rotation_left",
              "elbow_flexion_left")

#: Neck radius per head breadth (a modelling rule).
NECK_RADIUS_PER_HEAD_BREADTH = 0.4
#: The eyes behind the glabella (Pheasant, head length, "applications").
EYES_BEHIND_GLABELLA = 0.020
#: The lips' line below the eyes, as a fraction of eyes to chin (facial thirds).
MOUTH_FRACTION_EYES_TO_CHIN = 2.0 / 3.0

_LEAN, _YAW, _PITCH = 0, 1, 2
_SIDES = {"right": (-1.0, 3), "left": (1.0, 7)}  # (y sign, first pose index)
# bodies: 0 seat, 1 trunk, 2 head (yaw), 3 head (pitch), then per side (right, left)
# flexion, abduction, rotation (upper arm), elbow (forearm and hand)
_BODY = {"seat": 0, "trunk": 1, "head": 3, "upper_arm_right": 6, "forearm_right": 7,
         "upper_arm_left": 10, "forearm_left": 11}


@dataclass(frozen=True)
class BodyPart:
    """A capsule (length > 0, Drake's Capsule(radius, length): length between the caps' centres)
    or a sphere (length 0)."""

    name: str
    radius: float
    length: float


def _frame_with_z(direction: np.ndarray) -> np.ndarray:
    """A rotation whose z axis is `direction` (unit), x as close to the body's x as can be."""
    z = direction / np.linalg.norm(direction)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = helper - (helper @ z) * z
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


class SeatedBody:
    """The seated person of `dims` on a seat at `seat_position` (3,), turned by `seat_yaw`."""

    def __init__(self, dims: BodyDimensions, seat_position: np.ndarray, seat_yaw: float) -> None:
        self.dims = dims
        self.seat_position = np.array(seat_position, dtype=float).reshape(3)
        self.seat_yaw = float(seat_yaw)
        c, s = np.cos(self.seat_yaw), np.sin(self.seat_yaw)
        self.seat_rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

        d = dims
        hip_z = d.thigh_thickness / 2
        shoulder_z = d.sitting_shoulder_height
        self.eye_height = d.sitting_eye_height
        self.mouth_height = d.sitting_eye_height - MOUTH_FRACTION_EYES_TO_CHIN * (
            d.sitting_eye_height - d.sitting_chin_height)
        if d.sitting_height - d.head_breadth / 2 <= self.mouth_height:
            raise ValueError("the head is too short for its breadth (sitting height vs head "
                             "breadth)")
        head = head_parts(d.head_length, d.head_breadth, d.sitting_height - self.mouth_height)
        mouth_forward = mouth_on_surface(d.head_length, head)
        r_ua, r_fa, r_h = d.upper_arm_radius, d.forearm_radius, d.hand_radius
        upper_arm = d.shoulder_elbow_length - r_fa
        forearm = d.elbow_fingertip_length - r_fa - d.hand_length
        hand = d.hand_length - r_h
        torso_radius = d.chest_depth / 2
        thigh_radius = d.thigh_thickness / 2
        hip_y = d.hip_breadth_sitting / 2 - thigh_radius
        shoulder_y = d.shoulder_breadth_biacromial / 2
        self.lengths = {"upper_arm": upper_arm, "forearm": forearm, "hand": hand}

        # joints: (parent body, pose index, axis in parent, origin in parent)
        joints = [(0, _LEAN, (0, 1, 0), (0, 0, hip_z)),
                  (1, _YAW, (0, 0, 1), (0, 0, self.mouth_height - hip_z)),
                  (2, _PITCH, (0, 1, 0), (0, 0, 0))]
        for sign, first in _SIDES.values():
            flexion_body = len(joints) + 1
            joints += [(1, first, (0, -1, 0), (0, sign * shoulder_y, shoulder_z - hip_z)),
                       (flexion_body, first + 1, (sign, 0, 0), (0, 0, 0)),
                       (flexion_body + 1, first + 2, (0, 0, -sign), (0, 0, 0)),
                       (flexion_body + 2, first + 3, (0, -1, 0), (0, 0, -upper_arm))]
        self._parent = np.array([j[0] for j in joints], dtype=np.int64)
        self._coord = np.array([j[1] for j in joints], dtype=np.int64)
        self._axis = np.array([j[2] for j in joints], dtype=float)
        self._origin = np.array([j[3] for j in joints], dtype=float)

        # parts: name -> (body, start, end, radius), points in the body's frame
        neck_base = (0, 0, shoulder_z - hip_z)
        geometry = {name: (_BODY["head"], tuple(start), tuple(end), radius)
                    for name, (start, end, radius) in head.items()}
        geometry |= {
            "neck": (1, neck_base, (0, 0, self.mouth_height - hip_z),
                     NECK_RADIUS_PER_HEAD_BREADTH * d.head_breadth),
            "torso": (1, (0, 0, torso_radius - hip_z), (0, 0, shoulder_z - torso_radius - hip_z),
                      torso_radius),
            "shoulders": (1, (0, -shoulder_y, shoulder_z - hip_z),
                          (0, shoulder_y, shoulder_z - hip_z), r_ua),
        }
        for side in ("left", "right"):
            sign = _SIDES[side][0]
            geometry[f"upper_arm_{side}"] = (_BODY[f"upper_arm_{side}"], (0, 0, 0),
                                             (0, 0, -upper_arm), r_ua)
            geometry[f"forearm_{side}"] = (_BODY[f"forearm_{side}"], (0, 0, 0), (forearm, 0, 0),
                                           r_fa)
            geometry[f"hand_{side}"] = (_BODY[f"forearm_{side}"], (forearm, 0, 0),
                                        (forearm + hand, 0, 0), r_h)
            geometry[f"thigh_{side}"] = (0, (0, sign * hip_y, hip_z),
                                         (d.thigh_length, sign * hip_y, hip_z), thigh_radius)
        self._part_body = np.array([geometry[n][0] for n in PART_NAMES], dtype=np.int64)
        self._part_start = np.array([geometry[n][1] for n in PART_NAMES], dtype=float)
        self._part_end = np.array([geometry[n][2] for n in PART_NAMES], dtype=float)
        axes = self._part_end - self._part_start
        self.parts = tuple(BodyPart(n, float(geometry[n][3]), float(np.linalg.norm(e)))
                           for n, e in zip(PART_NAMES, axes, strict=True))
        self._part_center = (self._part_start + self._part_end) / 2
        self._part_rotation = np.array([_frame_with_z(e) if np.linalg.norm(e) > 0 else np.eye(3)
                                        for e in axes])
        # points of the head: mouth, eye (midway between the eyes), vertex, the head joint
        self._head_points = np.array([
            [mouth_forward, 0.0, 0.0],
            [d.head_length / 2 - EYES_BEHIND_GLABELLA, 0.0, self.eye_height - self.mouth_height],
            [0.0, 0.0, d.sitting_height - self.mouth_height],
            [0.0, 0.0, 0.0]])
        self._head_bodies = np.full(len(self._head_points), _BODY["head"], dtype=np.int64)
        self._zero = np.zeros(len(POSE_NAMES))

    def _args(self) -> tuple:
        return (self.seat_rotation, self.seat_position, self._parent, self._coord, self._axis,
                self._origin)

    def segments(self, pose: np.ndarray, pose_rate: np.ndarray,
                 pose_acceleration: np.ndarray) -> np.ndarray:
        """(m, 18) rows [start, end, their velocities, their accelerations] in the world, in
        `parts` order; exact time derivatives for the given pose rate and acceleration."""
        return segment_states(np.asarray(pose, dtype=float), np.asarray(pose_rate, dtype=float),
                              np.asarray(pose_acceleration, dtype=float), self.seat_rotation,
                              self.seat_position, self._parent, self._coord, self._axis,
                              self._origin, self._part_body, self._part_start, self._part_end)

    def frames(self, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The parts' geometry frames in the world, rotations (m,3,3) and origins (m,3): at the
        segment's midpoint, z from start to end (a sphere: its centre, the body's axes)."""
        return part_frames(np.asarray(pose, dtype=float), self.seat_rotation, self.seat_position,
                           self._parent, self._coord, self._axis, self._origin, self._part_body,
                           self._part_rotation, self._part_center)

    def head_points(self, pose: np.ndarray, pose_rate: np.ndarray | None = None,
                    pose_acceleration: np.ndarray | None = None) -> np.ndarray:
        """(4, 9) rows [position, velocity, acceleration] of the mouth, the eyes, the vertex
        and the head joint."""
        rate = self._zero if pose_rate is None else np.asarray(pose_rate, dtype=float)
        acceleration = (self._zero if pose_acceleration is None
                        else np.asarray(pose_acceleration, dtype=float))
        return fixed_point_states(np.asarray(pose, dtype=float), rate, acceleration,
                                  *self._args(), self._head_bodies, self._head_points)

    def mouth_point(self, pose: np.ndarray) -> np.ndarray:
        """The mouth in the world: the head's surface ahead of the lips (see the module)."""
        return self.head_points(pose)[0, :3]

    def mouth_state(self, pose: np.ndarray, pose_rate: np.ndarray,
                    pose_acceleration: np.ndarray) -> np.ndarray:
        """(3, 3) rows: the mouth's position, velocity and acceleration in the world."""
        return self.head_points(pose, pose_rate, pose_acceleration)[0].reshape(3, 3)

    def eye_point(self, pose: np.ndarray) -> np.ndarray:
        """Midway between the eyes, in the world."""
        return self.head_points(pose)[1, :3]

    def facing(self, pose: np.ndarray) -> np.ndarray:
        """The head's forward direction (unit) in the world: from the head joint to the mouth,
        the head body's x."""
        points = self.head_points(pose)
        forward = points[0, :3] - points[3, :3]
        return forward / np.linalg.norm(forward)

    def endpoint_speeds(self, poses: np.ndarray, rates: np.ndarray) -> np.ndarray:
        """For each row of poses (k, n) and rates (k, n), the largest speed of any part's end."""
        return peak_endpoint_speeds(np.ascontiguousarray(poses, dtype=float),
                                    np.ascontiguousarray(rates, dtype=float), *self._args(),
                                    self._part_body, self._part_start, self._part_end)
