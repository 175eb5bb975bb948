"""Obstacles as SceneGraph spheres, and the collision filters that keep queries finite.

A sphere of radius 0 is the paper's point obstacle. Like the paper's model
("there is no collision model in the simulation"), obstacles exert no force:
in a simulation they are anchored SceneGraph geometry that the plant does not
own (register_obstacles; robot/lwa4.py says why), so the plant computes no contact
and a link passes through. For Drake's CollisionChecker (the DiffIK peer) they
are plant-owned instead (add_obstacles), with a point-contact stiffness so
small (1e-12 N/m) that contact forces would be nil. Robot-robot and
obstacle-obstacle pairs are excluded before any query: FCL's signed distance
can loop forever on capsules that share an endpoint (SPEC §6), and neither kind
of pair is an obstacle-avoidance pair.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    CollisionFilterDeclaration,
    GeometryInstance,
    GeometrySet,
    MakePhongIllustrationProperties,
    ProximityProperties,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant

from lwa4_drake.geometry.critical_points import Obstacle

#: Radius (m) of the marker drawn for a point obstacle; it has no effect on the physics.
POINT_MARKER_RADIUS_M = 0.012
OBSTACLE_RGBA = np.array([0.95, 0.75, 0.1, 0.9])
#: Point-contact stiffness (N/m) of an obstacle: no force reaches the plant.
NO_CONTACT_STIFFNESS = 1e-12


def forceless_proximity() -> ProximityProperties:
    properties = ProximityProperties()
    AddContactMaterial(dissipation=0.0, point_stiffness=NO_CONTACT_STIFFNESS,
                       friction=CoulombFriction(0.0, 0.0), properties=properties)
    return properties


def add_obstacles(
    plant: MultibodyPlant, specs: Sequence[tuple[str, Sequence[float], float]]
) -> list[Obstacle]:
    """Register (name, centre, radius) spheres on the world body, before Finalize()."""
    world = plant.world_body()
    obstacles = []
    for name, centre, radius in specs:
        X_WO = RigidTransform(np.asarray(centre, dtype=float))
        geometry_id = plant.RegisterCollisionGeometry(
            world, X_WO, Sphere(radius), f"obstacle_{name}", forceless_proximity()
        )
        plant.RegisterVisualGeometry(
            world, X_WO, Sphere(max(radius, POINT_MARKER_RADIUS_M)), f"obstacle_{name}_visual",
            OBSTACLE_RGBA,
        )
        obstacles.append(Obstacle.sphere(name, centre, radius, geometry_id))
    return obstacles


def register_obstacles(
    scene_graph: SceneGraph, specs: Sequence[tuple[str, Sequence[float], float]]
) -> list[Obstacle]:
    """Register (name, centre, radius) spheres as anchored SceneGraph geometry of a source of
    their own ("obstacles"), with proximity and illustration roles; the plant does not own them."""
    if not specs:
        return []
    source = scene_graph.RegisterSource("obstacles")
    obstacles = []
    for name, centre, radius in specs:
        X_WO = RigidTransform(np.asarray(centre, dtype=float))
        proximity = GeometryInstance(X_WO, Sphere(radius), f"obstacle_{name}")
        proximity.set_proximity_properties(ProximityProperties())
        geometry_id = scene_graph.RegisterAnchoredGeometry(source, proximity)
        marker = GeometryInstance(X_WO, Sphere(max(radius, POINT_MARKER_RADIUS_M)),
                                  f"obstacle_{name}_visual")
        marker.set_illustration_properties(MakePhongIllustrationProperties(OBSTACLE_RGBA))
        scene_graph.RegisterAnchoredGeometry(source, marker)
        obstacles.append(Obstacle.sphere(name, centre, radius, geometry_id))
    return obstacles


def keep_only_robot_obstacle_pairs(
    scene_graph: SceneGraph, robot_ids: Sequence, obstacle_ids: Sequence
) -> None:
    """Exclude robot-robot and obstacle-obstacle pairs from every proximity query (the body
    parts of a person are obstacles too: part-part and part-sphere pairs go as well)."""
    declaration = CollisionFilterDeclaration().ExcludeWithin(GeometrySet(list(robot_ids)))
    if obstacle_ids:
        declaration = declaration.ExcludeWithin(GeometrySet(list(obstacle_ids)))
    scene_graph.collision_filter_manager().Apply(declaration)
