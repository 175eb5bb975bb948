"""Power and force limiting (ISO/TS 15066:2016, Annex A): how fast the robot may meet each
body region so that a contact stays below that region's force limit.

A contact of the robot's effective mass m_R with a body region of effective mass m_H and
spring constant k, at relative speed v, stores ½ μ v² in the region's spring,
μ = (1/m_H + 1/m_R)⁻¹ (the reduced mass). Its peak force is
F = √(μ k) v, so the permissible relative speed is

    v_max = F_max / √(μ k)                                                     (Annex A)

with F_max the region's maximum permissible quasi-static force, or twice that for a
transient contact where the standard allows it. Contact with the skull,
forehead and face is not permissible at all: no speed is allowed there (the serving task
approaches the mouth at feeding speeds and stops at a standoff instead).

The robot's effective mass at a point c moving along n̂ comes from its own dynamics,
m_R = 1 / (n̂ᵀ J_c M⁻¹ J_cᵀ n̂), the mass an impulse along n̂ at c meets (the standard's
simplified M/2 + m_payload is a stand-in for it). A payload enters through M
and J_c: the tool's mass belongs to the plant's last body.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BodyRegion:
    """One row of ISO/TS 15066 Table A.2: maximum permissible quasi-static force F (N),
    effective spring constant k (N/m), effective body mass m_H (kg); whether any contact is
    permissible at all (not for the skull, forehead and face)."""

    name: str
    max_force_n: float
    spring_constant_n_per_m: float
    body_mass_kg: float
    contact_permitted: bool = True


def _region(name: str, force: float, spring_n_per_mm: float, mass: float,
            permitted: bool = True) -> BodyRegion:
    return BodyRegion(name, force, 1e3 * spring_n_per_mm, mass, permitted)


#: ISO/TS 15066:2016 Table A.2 (F in N, k in N/mm, m_H in kg), the regions a seated person
#: offers a serving arm.
REGIONS = {r.name: r for r in (
    _region("skull and forehead", 130.0, 150.0, 4.4, permitted=False),
    _region("face", 65.0, 75.0, 4.4, permitted=False),
    _region("neck", 150.0, 50.0, 1.2),
    _region("back and shoulders", 210.0, 35.0, 40.0),
    _region("chest", 140.0, 25.0, 40.0),
    _region("abdomen", 110.0, 10.0, 40.0),
    _region("pelvis", 180.0, 25.0, 40.0),
    _region("upper arm", 150.0, 30.0, 3.0),
    _region("lower arm", 160.0, 40.0, 2.0),
    _region("hands and fingers", 140.0, 75.0, 0.6),
    _region("thighs", 220.0, 50.0, 75.0),
    _region("lower legs", 130.0, 60.0, 75.0),
)}

#: The seated person's body parts (person/body.py) by region: the cranium carries the skull
#: and the forehead, the face, nose and jaw the face (person/head.py).
PART_REGIONS = {
    "head": "skull and forehead", "face": "face", "nose": "face", "jaw": "face",
    "neck": "neck", "torso": "chest", "shoulders": "back and shoulders",
    "upper_arm_left": "upper arm", "upper_arm_right": "upper arm",
    "forearm_left": "lower arm", "forearm_right": "lower arm",
    "hand_left": "hands and fingers", "hand_right": "hands and fingers",
    "thigh_left": "thighs", "thigh_right": "thighs",
}


def region_of(part: str) -> BodyRegion:
    """The Table A.2 region of a body part of person/body.py."""
    return REGIONS[PART_REGIONS[part]]


def permissible_force(region: BodyRegion, transient: bool) -> float:
    """The force a contact with `region` may reach (N): F, doubled for a transient contact
    where contact is permitted at all (the quasi-static F elsewhere)."""
    return region.max_force_n * (2.0 if transient and region.contact_permitted else 1.0)


def region_row(part: str, transient: bool, face_speed: float) -> tuple[float, float, float,
                                                                        float]:
    """The safety filter's row of a part's region (control/safety/contact_speed.py): [F, k,
    m_H, cap] with F of permissible_force, and where no contact is permitted a cap at
    `face_speed` (m/s)."""
    region = region_of(part)
    return (permissible_force(region, transient), region.spring_constant_n_per_m,
            region.body_mass_kg, math.inf if region.contact_permitted else face_speed)


def reduced_mass(body_mass: float, robot_mass: float) -> float:
    """μ = (1/m_H + 1/m_R)⁻¹ (kg)."""
    return 1.0 / (1.0 / body_mass + 1.0 / robot_mass)


def permissible_speed(region: BodyRegion, robot_mass: float, transient: bool = False,
                      face_speed: float = 0.0) -> float:
    """v_max = F / √(μ k) (m/s), F doubled for a transient contact. Where no contact is
    permitted: the quasi-static speed capped at `face_speed`, by default 0 (the standard's
    "not permissible"; a feeding arm's cap approaches the mouth, safety.pfl_face_speed)."""
    speed = permissible_force(region, transient) / math.sqrt(
        reduced_mass(region.body_mass_kg, robot_mass) * region.spring_constant_n_per_m)
    return speed if region.contact_permitted else min(speed, face_speed)


def contact_force(region: BodyRegion, robot_mass: float, relative_speed: float) -> float:
    """The peak force of a transient contact at `relative_speed`: √(μ k) v (N)."""
    return math.sqrt(reduced_mass(region.body_mass_kg, robot_mass)
                     * region.spring_constant_n_per_m) * max(relative_speed, 0.0)


def effective_mass(M: np.ndarray, J_c: np.ndarray, direction: np.ndarray) -> float:
    """m_R = 1 / (n̂ᵀ J_c M⁻¹ J_cᵀ n̂) (kg) of the point whose translational Jacobian is J_c
    (3 × n), moving along the unit `direction`; inf where no joint moves it that way."""
    row = direction @ J_c
    mobility = float(row @ np.linalg.solve(M, row))
    return math.inf if mobility <= 0.0 else 1.0 / mobility
