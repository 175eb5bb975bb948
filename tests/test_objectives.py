"""Objective vectors: ġ against finite differences, bounds, direction, no-obstacle case."""

from __future__ import annotations

import numpy as np
import pytest

from lwa4_drake.control.objective.weights import DistanceWeight, Objective
from lwa4_drake.robot.lwa4 import q0
from tests.conftest import make_objective_rig, random_configuration

OBJECTIVES = [o.value for o in Objective]


@pytest.mark.parametrize("model", ["capsule", "line"])
@pytest.mark.parametrize("objective", OBJECTIVES)
def test_g_dot_matches_central_difference_of_g(objective, model, rng):
    obstacles = (("ob1", (0.04, 0.0, 0.65), 0.0), ("ob2", (0.14, 0.0, 0.32), 0.05),
                 ("ob3", (-0.2, 0.3, 0.5), 0.0))
    rig = make_objective_rig(objective=objective, model=model, obstacles=obstacles)
    h = 1e-6
    for _ in range(15):
        q = random_configuration(rng, rig.arm)
        qdot = rng.normal(size=7)
        result = rig.evaluate(q, qdot, gain=2.0)
        if np.any(result.distance < 2e-3):  # floors make g non-smooth there
            continue
        g_plus = rig.evaluate(q + h * qdot, gain=2.0).g
        g_minus = rig.evaluate(q - h * qdot, gain=2.0).g
        reference = (g_plus - g_minus) / (2 * h)
        np.testing.assert_allclose(result.g_dot, reference,
                                   atol=1e-5 * max(1.0, np.abs(reference).max()))


def test_g_is_exactly_zero_without_obstacles(rng):
    rig = make_objective_rig(obstacles=())
    for _ in range(5):
        result = rig.evaluate(random_configuration(rng, rig.arm), rng.normal(size=7), gain=20.0)
        assert np.array_equal(result.g, np.zeros(7))
        assert np.array_equal(result.g_dot, np.zeros(7))


def test_escape_speed_never_exceeds_v_m():
    weight = DistanceWeight(Objective.EXPONENTIAL, decay_length=1.0)
    d = np.linspace(-0.1, 2.0, 500)
    phi, _ = weight(d, 20.0)
    assert phi.max() == pytest.approx(20.0)  # saturated at and inside contact
    assert np.all(phi <= 20.0)
    assert np.all(np.diff(phi[d > 0]) < 0)


def test_escape_velocity_pushes_the_link_away():
    """Moving along g increases each single pair's distance: ḋ = φ |J_cᵀû|² >= 0."""
    for centre in [(0.04, 0.0, 0.65), (0.14, 0.0, 0.32), (0.0, -0.06, 0.6)]:
        rig = make_objective_rig(obstacles=(("ob", centre, 0.0),), links=(2,))
        q = q0()
        before = rig.evaluate(q, gain=1.0)
        step = 1e-3 * before.g / np.linalg.norm(before.g)
        after = rig.evaluate(q + step, gain=1.0)
        assert after.distance[0] > before.distance[0]


def test_matched_gain_gives_the_same_escape_speed():
    for objective in (Objective.RECIPROCAL, Objective.DISTANCE_SUM, Objective.DISTANCE_SQUARED):
        weight = DistanceWeight(objective, 1.0)
        k = weight.matched_gain(0.0717, 5.0)
        assert weight(np.array([0.0717]), k)[0][0] == pytest.approx(5.0 * np.exp(-0.0717))


def test_reciprocal_uses_its_floor_inside_contact():
    weight = DistanceWeight(Objective.RECIPROCAL, floor=1e-3)
    phi, dphi = weight(np.array([-0.01, 0.0, 1e-3]), 1.0)
    np.testing.assert_allclose(phi, 1e6)
    np.testing.assert_array_equal(dphi, 0.0)


def test_changing_the_gain_parameter_recomputes_g():
    rig = make_objective_rig(obstacles=(("ob", (0.04, 0.0, 0.65), 0.0),), links=(2,))
    root, _, _ = rig.arm.contexts(q0())
    context = rig.block.GetMyContextFromRoot(root)
    rig.block.set_gain(context, 1.0)
    g1 = rig.block.result(context).g.copy()
    rig.block.set_gain(context, 3.0)
    np.testing.assert_allclose(rig.block.result(context).g, 3.0 * g1)
