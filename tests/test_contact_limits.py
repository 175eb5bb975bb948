"""ISO/TS 15066 power and force limiting (person/contact_limits.py): the standard's worked
figures, the energy balance behind v_max, and the robot's effective mass held to Drake's
forward dynamics under a force at the point."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import JacobianWrtVariable

from lwa4_drake.person.body import PART_NAMES
from lwa4_drake.person.contact_limits import (
    PART_REGIONS,
    REGIONS,
    contact_force,
    effective_mass,
    permissible_speed,
    reduced_mass,
)
from lwa4_drake.robot.lwa4 import TOOL_FRAME, arm_plant


@pytest.mark.parametrize("region, transient, expected", [
    ("face", False, 0.17), ("skull and forehead", False, 0.24), ("chest", True, 1.0),
    ("hands and fingers", True, 1.4)])
def test_the_permissible_speeds_of_the_worked_example(region, transient, expected):
    # m_R ≈ 3.6 kg (SPEC §11); face and forehead are the quasi-static figures of the example
    r = REGIONS[region]
    if not r.contact_permitted:
        assert permissible_speed(r, 3.6, transient) == 0.0
        r = type(r)(r.name, r.max_force_n, r.spring_constant_n_per_m, r.body_mass_kg)
    assert permissible_speed(r, 3.6, transient) == pytest.approx(expected, rel=0.03)


def test_at_the_permissible_speed_the_spring_holds_the_contact_energy_at_the_force_limit():
    for region in REGIONS.values():
        if not region.contact_permitted:
            continue
        mu = reduced_mass(region.body_mass_kg, 2.5)
        v = permissible_speed(region, 2.5)
        # ½ μ v² = F² / 2k: the kinetic energy of the contact, all in the region's spring
        assert 0.5 * mu * v * v == pytest.approx(
            region.max_force_n ** 2 / (2.0 * region.spring_constant_n_per_m))
        assert contact_force(region, 2.5, v) == pytest.approx(region.max_force_n)
    assert set(PART_REGIONS) == set(PART_NAMES) and set(PART_REGIONS.values()) <= set(REGIONS)


def test_the_effective_mass_is_what_a_force_at_the_point_meets():
    plant = arm_plant()
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(5)
    tool = plant.GetFrameByName(TOOL_FRAME)
    body = tool.body()
    point = tool.GetFixedPoseInBodyFrame().translation()  # the tool point in its body
    world = plant.world_frame()
    for _ in range(5):
        plant.SetPositions(context, rng.uniform(-1.5, 1.5, plant.num_positions()))
        M = plant.CalcMassMatrix(context)
        J = plant.CalcJacobianTranslationalVelocity(
            context, JacobianWrtVariable.kV, body.body_frame(), point, world, world)
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)

        def acceleration(force):
            applied = ExternallyAppliedSpatialForce()
            applied.body_index, applied.p_BoBq_B = body.index(), point
            applied.F_Bq_W = SpatialForce(np.zeros(3), force)
            plant.get_applied_spatial_force_input_port().FixValue(context, [applied])
            return plant.EvalTimeDerivatives(context).get_generalized_velocity().CopyToVector()

        change = acceleration(10.0 * n) - acceleration(np.zeros(3))  # gravity cancels
        along = float(n @ J @ change)  # at rest the point accelerates by J q̈
        assert effective_mass(M, J, n) == pytest.approx(10.0 / along, rel=1e-6)
    assert effective_mass(np.eye(2), np.zeros((3, 2)), np.array([1.0, 0.0, 0.0])) == np.inf
