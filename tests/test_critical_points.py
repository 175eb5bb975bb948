"""Critical points from SceneGraph against hand geometry (point-segment and point-line)."""

from __future__ import annotations

import numpy as np
import pytest

from lwa4_drake.robot.dh import dh_frames, tool_position
from lwa4_drake.robot.lwa4 import q0
from tests.conftest import make_objective_rig, random_configuration

RADIUS = 0.04


def link_segments(q):
    """Axis segments of paper links 1-4 from the DH reference alone."""
    o = [frame[:3, 3] for frame in dh_frames(q)]
    return {1: (o[0], o[1]), 2: (o[2], o[3]), 3: (o[4], o[5]), 4: (o[7], tool_position(q))}


def nearest_on_axis(p, a, b, clamp=True):
    e = b - a
    s = np.dot(p - a, e) / np.dot(e, e)
    if clamp:
        s = np.clip(s, 0.0, 1.0)
    return a + s * e


def point_segment(p, a, b, clamp=True):
    return np.linalg.norm(nearest_on_axis(p, a, b, clamp) - p)


@pytest.mark.parametrize("model", ["capsule", "line"])
def test_distances_match_hand_geometry(model, rng):
    obstacles = tuple((f"ob{i}", tuple(rng.uniform([-0.5, -0.5, 0.0], [0.5, 0.5, 1.0])),
                       float(rng.choice([0.0, 0.03]))) for i in range(3))
    rig = make_objective_rig(model=model, obstacles=obstacles)
    for _ in range(40):
        q = random_configuration(rng, rig.arm)
        result = rig.evaluate(q)
        segments = link_segments(q)
        for k, key in enumerate(rig.arm.table.keys):
            link, name = key.split("/")
            _, centre, radius = next(o for o in obstacles if o[0] == name)
            a, b = segments[int(link[4:])]
            expected = point_segment(np.array(centre), a, b, clamp=model == "capsule")
            assert result.distance[k] == pytest.approx(expected - RADIUS - radius, abs=1e-9)
            exact = point_segment(np.array(centre), a, b) - RADIUS - radius
            assert result.capsule_distance[k] == pytest.approx(exact, abs=1e-9)
            # û points from the obstacle to the link, and the surface point is at distance d.
            u = result.direction[k]
            towards = nearest_on_axis(np.array(centre), a, b, clamp=model == "capsule") - centre
            np.testing.assert_allclose(u, towards / np.linalg.norm(towards), atol=1e-9)
            surface_gap = np.linalg.norm(result.surface_point[k] - np.array(centre))
            assert surface_gap - radius == pytest.approx(result.distance[k], abs=1e-9)


def test_capsule_direction_is_drakes_normal(rng):
    """û of the capsule model equals SceneGraph's n̂ (from the obstacle to the link)."""
    obstacles = (("a", (0.2, -0.1, 0.5), 0.0), ("b", (-0.1, 0.3, 0.8), 0.05))
    rig = make_objective_rig(model="capsule", obstacles=obstacles)
    lookup = rig.arm.table.lookup
    for _ in range(20):
        q = random_configuration(rng, rig.arm)
        result = rig.evaluate(q)
        _root, query = rig.arm.query(q)
        checked = set()
        for pair in query.ComputeSignedDistancePairwiseClosestPoints(np.inf):
            k, robot_is_A = lookup[(pair.id_A.get_value(), pair.id_B.get_value())]
            normal = pair.nhat_BA_W if robot_is_A else -pair.nhat_BA_W  # n̂_BA: from B to A
            np.testing.assert_allclose(result.direction[k], normal, atol=1e-9)
            checked.add(k)
        assert checked == set(range(rig.arm.table.num_pairs))


def test_paper_initial_distances_of_link_two():
    """Section 6.1: do1/do2 = 71.66/78.43 mm in the paper's line model, 71.83/78.43 capsules."""
    expected = {"line": (71.66, 78.43), "capsule": (71.83, 78.43)}
    for model, (do1, do2) in expected.items():
        rig = make_objective_rig(model=model, links=(2,))
        distances = dict(zip(rig.arm.table.keys, rig.evaluate(q0()).distance, strict=True))
        assert distances["link2/ob1"] * 1e3 == pytest.approx(do1, abs=0.05)
        assert distances["link2/ob2"] * 1e3 == pytest.approx(do2, abs=0.05)


def test_obstacle_on_the_axis_has_a_defined_direction():
    q = q0()
    a, b = link_segments(q)[2]
    centre = tuple((a + b) / 2)
    rig = make_objective_rig(obstacles=(("inside", centre, 0.0),), links=(2,))
    for model_rig in (rig, make_objective_rig(model="line", obstacles=(("inside", centre, 0.0),),
                                              links=(2,))):
        points = model_rig.evaluate(q)
        assert points.distance[0] == pytest.approx(-RADIUS, abs=1e-9)
        assert np.isfinite(points.direction).all()
        assert np.linalg.norm(points.direction[0]) == pytest.approx(1.0)
        assert abs(np.dot(points.direction[0], b - a)) < 1e-9
