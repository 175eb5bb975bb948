"""The load the arm holds at its tool, as its controller models it: a point mass m̂
at a known point of the tool (a spoon's bowl: the utensil's geometry is known, the food's
mass is not). The disturbance observer estimates m̂ (control/law/disturbance_observer.py)
and the controller (as a point mass on its chain's last body, robot/dynamics.py), the
observer and, through the controller's model port, the safety filter then compute M,
C(q, q̇)q̇ and g with it, so a payload is no longer only a torque the observer chases T late but an inertia the
model holds: with 0.3 kg at the LWA4's spoon the wrist's inertia is several times the
URDF's, and an acceleration the filter commands there is otherwise realized only in part.

A point mass m at p adds m J_pᵀJ_p to M, m J_pᵀJ̇_p q̇ to C(q, q̇)q̇ and m J_pᵀ g⃗ to the
generalized gravity (J_p the point's translational Jacobian); for the observer it is set as
the tool body's spatial inertia on a scratch context, so Drake's own M, C, g carry it.
"""

from __future__ import annotations

import copy

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    Frame,
    JacobianWrtVariable,
    SpatialInertia,
    UnitInertia,
)


class ToolLoad:
    """A point mass at `point` (m, in `frame`) on `frame`'s body, set on plant contexts."""

    def __init__(self, plant: MultibodyPlant, frame: Frame, point: np.ndarray) -> None:
        self.plant, self.body = plant, frame.body()
        self.point = frame.GetFixedPoseInBodyFrame() @ np.asarray(point, dtype=float)
        self.bare = self.body.CalcSpatialInertiaInBodyFrame(plant.CreateDefaultContext())

    def _plus(self, inertia: SpatialInertia, mass: float) -> SpatialInertia:
        if mass > 0.0:
            inertia += SpatialInertia(mass, self.point, UnitInertia.PointMass(self.point))
        return inertia

    def set_mass(self, plant_context, mass: float) -> None:
        """The body's inertia at `plant_context` = the URDF's + `mass` at the point."""
        self.body.SetSpatialInertiaInBodyFrame(plant_context,
                                               self._plus(copy.copy(self.bare), mass))

    def add_mass(self, plant_context, mass: float) -> None:
        """The body's inertia at `plant_context` grows by `mass` at the point (the simulated
        plant's payload, simulation/model_error.py)."""
        self.body.SetSpatialInertiaInBodyFrame(plant_context, self._plus(
            self.body.CalcSpatialInertiaInBodyFrame(plant_context), mass))

    def gravity_per_kg(self, plant_context) -> np.ndarray:
        """J_pᵀ g⃗ (n): the generalized gravity force of 1 kg at the point."""
        world = self.plant.world_frame()
        J = self.plant.CalcJacobianTranslationalVelocity(
            plant_context, JacobianWrtVariable.kV, self.body.body_frame(), self.point, world,
            world)
        return J.T @ self.plant.gravity_field().gravity_vector()
