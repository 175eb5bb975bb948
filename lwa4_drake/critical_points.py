"""Critical points: the point of each link nearest each obstacle (Section 5).

One computation serves every objective and both distance models:

* Drake's SceneGraph signed-distance query gives, for every (link capsule,
  obstacle sphere) pair, the exact distance d and the witness point on the
  capsule.
* The witness point fixes the critical point on the link's axis segment
  c = a + s·e (s in [0, 1]; a, e the axis start and vector in the world),
  and û = (c − o)/|c − o| points from the obstacle centre o to it: for a
  sphere against a capsule this is Drake's normal n̂ (tests check it).
* distance_model "capsule" (default) keeps these. "line" is the paper's model
  (Section 6.1 numbers, drawback 2): the same axis point is slid, unclamped, to
  the foot of the perpendicular from the obstacle centre on the infinite line
  through the link axis, d = |c − o| − r_link − r_obstacle, û = (c − o)/|c − o|.
  Where that foot lies on the segment both models agree exactly.

The exact capsule distance is kept in either model for collision reporting.
A point obstacle exactly on a link axis has no direction; then û is a fixed
unit vector perpendicular to the link (documented fallback, never NaN).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from functools import cached_property

import numpy as np
from pydrake.geometry import GeometryId, QueryObject

from lwa4_drake.robot import NUM_JOINTS, LinkCapsule


class DistanceModel(str, Enum):
    CAPSULE = "capsule"
    LINE = "line"


#: Below this centre-to-axis distance (m) the direction û is taken from the fallback.
DIRECTION_EPSILON_M = 1e-9


@dataclass(frozen=True)
class ObstacleSphere:
    name: str
    centre: np.ndarray
    radius: float
    geometry_id: GeometryId


@dataclass(frozen=True)
class PairTable:
    """The (link, obstacle) pairs in a fixed order, with their static geometry.

    Built once per diagram; per-pair arrays are indexed by the pair number.
    """

    links: tuple[LinkCapsule, ...]
    obstacles: tuple[ObstacleSphere, ...]
    link_of_pair: np.ndarray  # (p,) index into links
    obstacle_of_pair: np.ndarray  # (p,) index into obstacles

    @classmethod
    def all_pairs(cls, links, obstacles) -> PairTable:
        li, oi = np.meshgrid(np.arange(len(links)), np.arange(len(obstacles)), indexing="ij")
        return cls(tuple(links), tuple(obstacles), li.ravel(), oi.ravel())

    @property
    def num_pairs(self) -> int:
        return len(self.link_of_pair)

    @property
    def keys(self) -> list[str]:
        """Pair names in the paper's numbering, e.g. "link2/ob1"."""
        return [
            f"link{self.links[i].paper_link}/{self.obstacles[j].name}"
            for i, j in zip(self.link_of_pair, self.obstacle_of_pair, strict=True)
        ]

    @cached_property
    def lookup(self) -> dict[tuple[int, int], tuple[int, bool]]:
        """(id_A, id_B) values in either order -> (pair index, whether A is the robot).

        Keyed by the ids' integer values: hashing GeometryId objects costs twice as much.
        """
        table = {}
        for k, (i, j) in enumerate(zip(self.link_of_pair, self.obstacle_of_pair, strict=True)):
            robot = self.links[i].geometry_id.get_value()
            obstacle = self.obstacles[j].geometry_id.get_value()
            table[(robot, obstacle)] = (k, True)
            table[(obstacle, robot)] = (k, False)
        return table

    @cached_property
    def geometry(self) -> dict[str, np.ndarray]:
        """Per-pair static arrays: joint counts and masks, lengths, radii, obstacle centres."""
        links = [self.links[i] for i in self.link_of_pair]
        joint_count = np.array([link.joint_count for link in links], dtype=int)
        obstacles = [self.obstacles[j] for j in self.obstacle_of_pair]
        return {
            "joint_count": joint_count,
            "moved_by": np.arange(NUM_JOINTS)[:, None] < joint_count[None, :],
            "length": np.array([link.length for link in links]),
            "link_radius": np.array([link.radius for link in links]),
            "obstacle_radius": np.array([ob.radius for ob in obstacles]),
            "centre": np.array([ob.centre for ob in obstacles]).reshape(-1, 3),
        }


@dataclass(frozen=True)
class CriticalPoints:
    """Per-pair results, each array's first axis the pair index."""

    distance: np.ndarray  # (p,) d_ij of the chosen model
    capsule_distance: np.ndarray  # (p,) exact signed distance from Drake
    direction: np.ndarray  # (p,3) û_ij, from the obstacle towards the link
    axis_point: np.ndarray  # (p,3) c, critical point on the link axis
    surface_point: np.ndarray  # (p,3) c − r û, nearest link surface point (for display)
    axis_start: np.ndarray  # (p,3) a
    axis_vector: np.ndarray  # (p,3) e = b − a
    s: np.ndarray  # (p,) c = a + s e
    sliding: np.ndarray  # (p,) True where s is free (not clamped at an end)
    centre_distance: np.ndarray  # (p,) |c − o|
    obstacle_centre: np.ndarray  # (p,3) o
    joint_count: np.ndarray  # (p,) k: joints 1..k move the pair's link
    moved_by: np.ndarray  # (n, p) bool: joint j moves the pair's link

    @classmethod
    def empty(cls) -> CriticalPoints:
        """No pairs (a scenario without obstacles)."""
        none, none3 = np.zeros(0), np.zeros((0, 3))
        return cls(none, none, none3, none3, none3, none3, none3, none, np.zeros(0, bool),
                   none, none3, np.zeros(0, int), np.zeros((NUM_JOINTS, 0), bool))


def rowdot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot products of two (k, 3) arrays (cheaper than np.sum(a * b, axis=1))."""
    return np.einsum("ij,ij->i", a, b)


def perpendicular_unit(e: np.ndarray) -> np.ndarray:
    """A fixed unit vector perpendicular to each row of e (the direction fallback)."""
    e_hat = e / np.linalg.norm(e, axis=1, keepdims=True)
    helper = np.where(np.abs(e_hat[:, [0]]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    u = helper - np.sum(helper * e_hat, axis=1, keepdims=True) * e_hat
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def compute_critical_points(
    query_object: QueryObject, table: PairTable, model: DistanceModel
) -> CriticalPoints:
    """Query SceneGraph for every pair and build the critical points (inputs of eqs. 17-18)."""
    p = table.num_pairs
    if p == 0:
        return CriticalPoints.empty()
    geo = table.geometry
    lookup = table.lookup
    index, distances, witness_z = [], [], []
    for pair in query_object.ComputeSignedDistancePairwiseClosestPoints(np.inf):
        entry = lookup.get((pair.id_A.get_value(), pair.id_B.get_value()))
        if entry is None:  # a link that does not take part
            continue
        k, robot_is_A = entry
        index.append(k)
        distances.append(pair.distance)
        witness_z.append((pair.p_ACa if robot_is_A else pair.p_BCb)[2])
    if len(set(index)) != p:
        raise RuntimeError("the signed-distance query missed a link-obstacle pair")
    capsule_distance = np.array(distances)
    witness_z = np.array(witness_z)
    if index != list(range(p)):  # Drake's order is not the table's
        order = np.argsort(index)
        capsule_distance, witness_z = capsule_distance[order], witness_z[order]

    # A capsule's axis is the z axis of its frame G, centred on G's origin.
    X = np.array([query_object.GetPoseInWorld(link.geometry_id).GetAsMatrix34()
                  for link in table.links])[table.link_of_pair]
    axis_vector = X[:, :, 2] * geo["length"][:, None]
    axis_start = X[:, :, 3] - 0.5 * axis_vector
    centre, radius = geo["centre"], geo["link_radius"]
    if model is DistanceModel.LINE:
        s = rowdot(centre - axis_start, axis_vector) / geo["length"] ** 2
        sliding = np.ones(p, dtype=bool)
    else:
        s = np.minimum(np.maximum(witness_z / geo["length"] + 0.5, 0.0), 1.0)
        sliding = (s > 0.0) & (s < 1.0)
    axis_point = axis_start + s[:, None] * axis_vector
    offset = axis_point - centre
    centre_distance = np.sqrt(rowdot(offset, offset))
    distance = capsule_distance
    if model is DistanceModel.LINE:
        distance = centre_distance - radius - geo["obstacle_radius"]
    direction = offset / np.maximum(centre_distance, DIRECTION_EPSILON_M)[:, None]
    degenerate = (centre_distance < DIRECTION_EPSILON_M) | ~(
        np.abs(rowdot(direction, direction) - 1.0) < 1e-6
    )
    if degenerate.any():
        direction = np.where(degenerate[:, None], perpendicular_unit(axis_vector), direction)
    return CriticalPoints(
        distance=distance,
        capsule_distance=capsule_distance,
        direction=direction,
        axis_point=axis_point,
        surface_point=axis_point - radius[:, None] * direction,
        axis_start=axis_start,
        axis_vector=axis_vector,
        s=s,
        sliding=sliding,
        centre_distance=centre_distance,
        obstacle_centre=centre,
        joint_count=geo["joint_count"],
        moved_by=geo["moved_by"],
    )
