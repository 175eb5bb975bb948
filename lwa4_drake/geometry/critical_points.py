"""Critical points: the point of each link nearest each obstacle (Section 5).

One computation serves every objective and both distance models:

* Drake's SceneGraph signed-distance query gives, for every (link capsule,
  obstacle sphere) pair, the exact distance d (PairQuery reads them in the
  table's order). The body parts of a person are capsules that move: their
  segments, velocities and accelerations come each tick from the person's
  motion (PairTable.obstacle_motion), and their distances are the kernel's
  closed form (geometry/critical_points_kernels.py says why).
* The critical point on the link's axis segment c = a + s·e is the point
  nearest the obstacle's segment (Drake's witness point lies on their common
  normal), and û points from the obstacle's nearest axis point to it: Drake's
  normal n̂ (tests check both). The "line"
  model is the paper's (Section 6.1 numbers, drawback 2): the foot of the
  perpendicular on the infinite line through the link axis. The arithmetic is
  compiled (geometry/critical_points_kernels.py, which states the model in full).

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

from lwa4_drake.geometry.critical_points_kernels import critical_points
from lwa4_drake.robot.arm import LinkCapsule
from lwa4_drake.robot.kinematics import ArmKinematics


class DistanceModel(str, Enum):
    CAPSULE = "capsule"
    LINE = "line"

#: Columns of an obstacle's motion row: [start, end, their velocities, their accelerations].
MOTION_SIZE = 18


@dataclass(frozen=True)
class Obstacle:
    """A sphere (start == end) or a capsule segment start→end of `radius`.

    A `moving` obstacle (a body part) takes its segment from the person's motion each
    tick; its start and end here are NaN.
    """

    name: str
    start: np.ndarray
    end: np.ndarray
    radius: float
    geometry_id: GeometryId
    moving: bool = False

    @classmethod
    def sphere(cls, name: str, centre, radius: float, geometry_id: GeometryId) -> Obstacle:
        centre = np.asarray(centre, dtype=float)
        return cls(name, centre, centre, radius, geometry_id)

    @property
    def centre(self) -> np.ndarray:
        return (self.start + self.end) / 2

    @property
    def motion_row(self) -> np.ndarray:
        """The static row: at rest."""
        return np.concatenate([self.start, self.end, np.zeros(MOTION_SIZE - 6)])


@dataclass(frozen=True)
class PairTable:
    """The (link, obstacle) pairs in a fixed order, with their static geometry.

    Built once per diagram; per-pair arrays are indexed by the pair number.
    """

    links: tuple[LinkCapsule, ...]
    obstacles: tuple[Obstacle, ...]  # the static ones first, then the moving ones
    link_of_pair: np.ndarray  # (p,) index into links
    obstacle_of_pair: np.ndarray  # (p,) index into obstacles
    #: Every obstacle as perceived (perception/observer.py): its motion row comes from the
    #: tracker, static or not, and its distance from the kernel's closed form, not Drake's.
    perceived: bool = False

    @classmethod
    def all_pairs(cls, links, obstacles) -> PairTable:
        obstacles = sorted(obstacles, key=lambda ob: ob.moving)
        li, oi = np.meshgrid(np.arange(len(links)), np.arange(len(obstacles)), indexing="ij")
        return cls(tuple(links), tuple(obstacles), li.ravel(), oi.ravel())

    @property
    def num_pairs(self) -> int:
        return len(self.link_of_pair)

    @property
    def keys(self) -> list[str]:
        """Pair names "LINK/OBSTACLE" by the robot file's link names, e.g. "link2/ob1"."""
        return [
            f"{self.links[i].name}/{self.obstacles[j].name}"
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

    @property
    def num_moving(self) -> int:
        return sum(ob.moving for ob in self.obstacles)

    @property
    def num_motion_rows(self) -> int:
        """The motion rows an input supplies each tick: the moving obstacles', or every
        obstacle's when perceived."""
        return len(self.obstacles) if self.perceived else self.num_moving

    @cached_property
    def geometry(self) -> dict[str, np.ndarray]:
        """Per-pair static arrays: body index (0-based; joints 0..body move it), the axis'
        start z0 and extent z1 − z0 along the body's z, link radii, obstacle index, whether
        Drake gives the distance (a static sphere); per obstacle: radii."""
        links = [self.links[i] for i in self.link_of_pair]
        return {
            "body": np.array([link.joint_count - 1 for link in links], dtype=np.int64),
            "start": np.array([link.z0 for link in links]),
            "extent": np.array([link.z1 - link.z0 for link in links]),
            "link_radius": np.array([link.radius for link in links]),
            "obstacle": self.obstacle_of_pair.astype(np.int64),
            "obstacle_radius": np.array([ob.radius for ob in self.obstacles]),
            "from_drake": np.array([not (self.obstacles[j].moving or self.perceived)
                                    for j in self.obstacle_of_pair], dtype=np.bool_),
        }

    @cached_property
    def static_motion(self) -> np.ndarray:
        """(m_static, 18) motion rows of the static obstacles."""
        rows = [ob.motion_row for ob in self.obstacles if not ob.moving]
        return np.array(rows).reshape(-1, MOTION_SIZE)

    def obstacle_motion(self, moving: np.ndarray | None = None) -> np.ndarray:
        """(m, 18) motion rows of all obstacles: the static rows, then `moving` (the body
        parts' rows, in the table's order of the moving obstacles); when perceived, `moving`
        holds every obstacle's row."""
        rows = self.num_motion_rows
        if not rows:
            return self.static_motion
        if moving is None or moving.size != MOTION_SIZE * rows:
            raise ValueError(f"the table's {rows} {'perceived' if self.perceived else 'moving'} "
                             "obstacles need their motion rows")
        if self.perceived:
            return moving.reshape(-1, MOTION_SIZE)
        return np.concatenate([self.static_motion, moving.reshape(-1, MOTION_SIZE)])


@dataclass(frozen=True)
class CriticalPoints:
    """Per-pair results, each array's first axis the pair index."""

    distance: np.ndarray  # (p,) d_ij of the chosen model
    capsule_distance: np.ndarray  # (p,) exact signed distance (Drake's for the spheres)
    direction: np.ndarray  # (p, 3) û_ij, from the obstacle towards the link
    surface_point: np.ndarray  # (p, 3) c − r û, nearest link surface point
    JTu: np.ndarray  # (p, n) J_cᵀû = ∂d/∂q
    JTu_rate: np.ndarray  # (p, n) its rate along q̇
    distance_rate: np.ndarray  # (p,) ḋ = (J_cᵀû)·q̇ − û·v_o
    obstacle_rate: np.ndarray  # (p,) û·v_o, the obstacle's approach speed
    obstacle_drift: np.ndarray  # (p,) the obstacle's part of ḧ
    across_speed: np.ndarray  # (p, 3) the speeds an error in c and û can expose (kernel's)


class PairQuery:
    """Reads Drake's pairwise signed distances into the table's pair order.

    Drake sorts the results of ComputeSignedDistancePairwiseClosestPoints by
    (id_A, id_B), and with max_distance = ∞ every unfiltered pair is returned,
    so the order is learnt from the ids once and then only the count checked.
    With a person in the scene only the static spheres' pairs are asked for, one
    by one; the body parts' distances are the kernel's closed form
    (geometry/critical_points_kernels.py says why), NaN here.
    """

    def __init__(self, table: PairTable) -> None:
        self.table = table
        self._count = -1  # results per query when the order was learnt
        self._order: list[int] = []  # result index of each table pair
        from_drake = table.geometry["from_drake"]
        #: Whether any pair's distance comes from Drake.
        self.needs_query = bool(from_drake.any())
        self._one_by_one = [
            (k, table.links[table.link_of_pair[k]].geometry_id,
             table.obstacles[table.obstacle_of_pair[k]].geometry_id)
            for k in np.flatnonzero(from_drake)] if not from_drake.all() else None

    def _learn(self, pairs) -> None:
        lookup, found = self.table.lookup, {}
        for i, pair in enumerate(pairs):
            entry = lookup.get((pair.id_A.get_value(), pair.id_B.get_value()))
            if entry is not None:
                found[entry[0]] = (i, entry[1])
        if sorted(found) != list(range(self.table.num_pairs)):
            raise RuntimeError("the signed-distance query missed a link-obstacle pair")
        self._order = [found[k][0] for k in range(self.table.num_pairs)]
        self._count = len(pairs)

    def __call__(self, query_object: QueryObject) -> np.ndarray:
        """The exact signed distance of each pair (p,) that Drake gives (NaN for the rest)."""
        if self._one_by_one is not None:
            distance = np.full(self.table.num_pairs, np.nan)
            for k, link, obstacle in self._one_by_one:
                distance[k] = query_object.ComputeSignedDistancePairClosestPoints(
                    link, obstacle).distance
            return distance
        pairs = query_object.ComputeSignedDistancePairwiseClosestPoints(np.inf)
        if len(pairs) != self._count:
            self._learn(pairs)
        return np.array([pairs[i].distance for i in self._order])


def compute_critical_points(
    table: PairTable, capsule_distance: np.ndarray, kinematics: ArmKinematics,
    model: DistanceModel, moving: np.ndarray | None = None,
) -> CriticalPoints:
    """The critical points (inputs of eqs. 17-18) from PairQuery's exact distances; `moving`
    the body parts' motion rows (m_moving, 18) when the table has any."""
    geo = table.geometry
    distance, direction, surface, JTu, JTu_rate, d_rate, obstacle_rate, obstacle_drift, \
        across_speed = critical_points(
            capsule_distance, geo["body"], geo["start"], geo["extent"], geo["link_radius"],
            geo["obstacle"], geo["obstacle_radius"], table.obstacle_motion(moving), geo["from_drake"],
            model is DistanceModel.LINE,
            kinematics.origins, kinematics.screws, kinematics.screw_rates, kinematics.twists)
    if model is not DistanceModel.LINE:  # the body parts' exact distances are the kernel's
        capsule_distance = np.where(geo["from_drake"], capsule_distance, distance)
    return CriticalPoints(distance, capsule_distance, direction, surface, JTu, JTu_rate, d_rate,
                          obstacle_rate, obstacle_drift, across_speed)
