"""The arm's dynamics from the plant's own parameters, read once: M, C(q, q̇)q̇ and τ_g at a
state by the compiled CRBA and RNEA (robot/dynamics_kernels.py), with no call into Drake.

Each moving body of the chain carries the bodies welded to it (a payload, a flange): their
spatial inertias are summed about its origin, in its frame. The terms are those of the
plant's context at construction (its masses and inertias as parameters); tests hold them to
Drake's CalcMassMatrix, CalcBiasTerm and CalcGravityGeneralizedForces to 1e-12 of their
largest entry. Not modelled (refused): a joint actuator's reflected rotor inertia.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context

from lwa4_drake.robot.dynamics_kernels import chain_dynamics
from lwa4_drake.robot.kinematics import ChainKinematics


class ArmDynamics(NamedTuple):
    """M v̇ + C(q, v)v = τ_g + τ at one state [q; q̇]."""

    M: np.ndarray  # (n, n)
    bias: np.ndarray  # (n,) C(q, q̇)q̇
    gravity: np.ndarray  # (n,) τ_g


class ChainDynamics:
    """The dynamics of a chain (ChainKinematics) of `plant`, with the masses and inertias of
    `context` (default: the plant's defaults)."""

    def __init__(self, plant: MultibodyPlant, chain: ChainKinematics,
                 context: Context | None = None) -> None:
        context = context or plant.CreateDefaultContext()
        for index in plant.GetJointActuatorIndices():
            actuator = plant.get_joint_actuator(index)
            if actuator.default_reflected_inertia() != 0.0:
                raise ValueError(f"{actuator.name()}: a reflected rotor inertia, which the "
                                 "compiled dynamics do not model")
        self.kinematics = chain
        masses, coms, inertias = [], [], []
        for body in chain.bodies:
            mass, com, inertia = welded_inertia(plant, context, body)
            masses.append(mass)
            coms.append(com)
            inertias.append(inertia)
        self.masses, self.coms, self.inertias = np.array(masses), np.array(coms), np.array(
            inertias)
        self.gravity = np.array(plant.gravity_field().gravity_vector(), dtype=float)

    @property
    def constants(self) -> tuple[np.ndarray, ...]:
        """The constant arrays, in the order chain_dynamics takes them after q and q̇."""
        k = self.kinematics
        return (k.base_rotation, k.base_translation, k.joint_rotations, k.joint_translations,
                self.masses, self.coms, self.inertias, self.gravity)

    def holding(self, mass: float, point: np.ndarray) -> tuple[np.ndarray, ...]:
        """The constants with a point mass `mass` (kg) at `point` (m, in the last body's frame)
        added to the last body: a tool load (control/law/tool_load.py)."""
        masses, coms, inertias = self.masses.copy(), self.coms.copy(), self.inertias.copy()
        m, c, total = masses[-1], coms[-1], masses[-1] + mass
        com = (m * c + mass * point) / total
        inertias[-1] = inertias[-1] + _shifted(m, c - com) + _shifted(mass, point - com)
        masses[-1], coms[-1] = total, com
        return (*self.constants[:4], masses, coms, inertias, self.gravity)

    def __call__(self, q: np.ndarray, qdot: np.ndarray) -> ArmDynamics:
        return ArmDynamics(*chain_dynamics(np.asarray(q, dtype=float),
                                           np.asarray(qdot, dtype=float), *self.constants))


def _shifted(mass: float, offset: np.ndarray) -> np.ndarray:
    """The parallel-axis term of `mass` at `offset`: m(|r|² 1 − r rᵀ)."""
    return mass * (offset @ offset * np.eye(3) - np.outer(offset, offset))


def welded_inertia(plant: MultibodyPlant, context: Context,
                   body) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, centre of mass, rotational inertia about it) of `body` with every body welded to
    it, in its frame."""
    X_WB = body.EvalPoseInWorld(context)
    mass, first_moment, about_origin = 0.0, np.zeros(3), np.zeros((3, 3))
    for other in plant.GetBodiesWeldedTo(body):
        X_BC = X_WB.InvertAndCompose(other.EvalPoseInWorld(context))
        M_CBo_B = other.CalcSpatialInertiaInBodyFrame(context).ReExpress(
            X_BC.rotation()).Shift(-X_BC.translation())
        mass += M_CBo_B.get_mass()
        first_moment += M_CBo_B.get_mass() * M_CBo_B.get_com()
        about_origin += M_CBo_B.CalcRotationalInertia().CopyToFullMatrix3()
    if not mass > 0.0:
        raise ValueError(f"{body.name()}: the chain's body and those welded to it have no mass")
    com = first_moment / mass
    return mass, com, about_origin - _shifted(mass, com)
