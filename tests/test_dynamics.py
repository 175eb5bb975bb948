"""The compiled dynamics (robot/dynamics.py) against Drake's: M, C(q, q̇)q̇ and τ_g at random
states on both shipped arms, with a welded body and with the context's own masses."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia, UnitInertia

from lwa4_drake.robot.arm import robot
from lwa4_drake.control.law.tool_load import ToolLoad
from lwa4_drake.robot.dynamics import ArmDynamics, ChainDynamics
from lwa4_drake.robot.dynamics_kernels import chain_dynamics
from lwa4_drake.robot.kinematics import ChainKinematics

TOLERANCE = 1e-12


def _dynamics(plant, frame, context=None) -> ChainDynamics:
    return ChainDynamics(plant, ChainKinematics(plant, frame), context)


def _drake(plant, context, q, v):
    plant.SetPositions(context, q)
    plant.SetVelocities(context, v)
    return (plant.CalcMassMatrix(context), plant.CalcBiasTerm(context),
            plant.CalcGravityGeneralizedForces(context))


def _assert_like_drake(plant, context, dynamics, seed, count=25):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q, v = rng.uniform(-np.pi, np.pi, 7), rng.uniform(-3.0, 3.0, 7)
        ours = dynamics(q, v)
        for mine, theirs in zip(ours, _drake(plant, context, q, v), strict=True):
            np.testing.assert_allclose(mine, theirs, rtol=0, atol=TOLERANCE * max(
                1.0, np.abs(theirs).max()))
    M = ours.M
    assert np.allclose(M, M.T, atol=0) and np.linalg.eigvalsh(M).min() > 0


@pytest.mark.parametrize("name", ["lwa4", "kinova_gen3"])
def test_mass_matrix_bias_and_gravity_equal_drakes_at_random_states(name):
    arm = robot(name)
    plant = arm.plant
    dynamics = _dynamics(plant, plant.GetFrameByName(arm.tool_frame))
    _assert_like_drake(plant, plant.CreateDefaultContext(), dynamics, seed=7)
    assert dynamics.masses.size == 7 and (dynamics.masses > 0).all()


def test_a_body_welded_to_the_last_link_is_carried_by_it():
    """A 0.8 kg cylinder welded 0.1 m beyond the LWA4's flange, off its axis and turned."""
    arm = robot("lwa4")
    plant = MultibodyPlant(0.0)
    model = arm.add_to(plant)
    inertia = SpatialInertia(0.8, np.zeros(3), UnitInertia.SolidCylinder(0.03, 0.1,
                                                                         [0.0, 0.0, 1.0]))
    cup = plant.AddRigidBody("cup", model, inertia)
    last = plant.GetFrameByName(arm.tool_frame, model).body()
    plant.WeldFrames(last.body_frame(), cup.body_frame(),
                     RigidTransform(RollPitchYaw(0.4, -0.3, 1.1), [0.02, -0.01, 0.18]))
    plant.Finalize()
    dynamics = _dynamics(plant, plant.GetFrameByName(arm.tool_frame, model))
    bare = _dynamics(arm.plant, arm.plant.GetFrameByName(arm.tool_frame))
    assert dynamics.masses[-1] == pytest.approx(bare.masses[-1] + 0.8)
    _assert_like_drake(plant, plant.CreateDefaultContext(), dynamics, seed=8)


def test_the_terms_are_those_of_the_context_given():
    """A payload set on the context (as simulation/model_error.py sets one) is read."""
    arm = robot("kinova_gen3")
    plant = arm.plant
    context = plant.CreateDefaultContext()
    last = ChainKinematics(plant, plant.GetFrameByName(arm.tool_frame)).bodies[-1]
    bare = last.CalcSpatialInertiaInBodyFrame(context)
    last.SetSpatialInertiaInBodyFrame(context, SpatialInertia(
        bare.get_mass() + 1.5, bare.get_com(), bare.get_unit_inertia()))
    dynamics = _dynamics(plant, plant.GetFrameByName(arm.tool_frame), context)
    default = _dynamics(plant, plant.GetFrameByName(arm.tool_frame))
    assert dynamics.masses[-1] == pytest.approx(default.masses[-1] + 1.5)
    _assert_like_drake(plant, context, dynamics, seed=9, count=10)


@pytest.mark.parametrize("name", ["lwa4", "kinova_gen3"])
def test_a_tool_load_held_is_drakes_with_the_load_on_the_context(name):
    """0.3 kg at the spoon's bowl (control.load_point), as ToolLoad sets it on a context."""
    arm = robot(name)
    plant = arm.plant
    frame = plant.GetFrameByName(arm.tool_frame)
    load = ToolLoad(plant, frame, np.array([0.0, 0.0, 0.05]))
    context = plant.CreateDefaultContext()
    load.set_mass(context, 0.3)
    chain = ChainKinematics(plant, frame)
    dynamics = ChainDynamics(plant, chain)
    X_LT = load.body.body_frame().CalcPose(context, chain.bodies[-1].body_frame())
    held = dynamics.holding(0.3, X_LT @ load.point)

    class Held:
        def __call__(self, q, v):
            return ArmDynamics(*chain_dynamics(q, v, *held))

    _assert_like_drake(plant, context, Held(), seed=10, count=10)
