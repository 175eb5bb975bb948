"""Power and force limiting judged on a logged run (ISO/TS 15066 Annex A): the
robot's approach to each body region, and every contact, with its cause. Post-processing
only, like person/separation_monitor.py.

Per (link, body part) pair and sample, the robot's own speed towards the part is
v_r = −(J_cᵀn̂)·q̇ = −(ḋ + n̂·v_o) (n̂ from the part towards the link), the part's
v_h = n̂·v_o, and the closing speed v_rel = −ḋ = v_r + v_h.

* Approach violations: samples (ticks) where, for some pair, the robot moves towards a part
  closer than its clearance d_s (v_r > APPROACH_TOLERANCE_M_S), or towards a part within the
  activation distance faster than its region's permissible speed (person/contact_limits.py,
  with the robot's effective mass at that sample; the face, skull and forehead at the
  feeding cap). m_R is only computed where v_r exceeds the least v_max any mass could give.
  Those during a contact (some d < 0: the filter then holds what it can, stage 4) are
  counted apart too, and so are those that break the first rule alone
  (`clearance_rule_violations`, against `samples_within_activation`: samples with some part
  within the activation distance).
* Pass-through: a contact deeper than the part's own radius has the part's axis (its
  bone) inside the link's capsule, which no body allows: the simulated person is kinematic
  and nothing stops him at the arm. From then on n̂ turns about the link's axis and reverses
  once the part's axis crosses it, so the robot's unchanged motion away from the part reads
  as motion towards it; from that sample to the contact's end, that pair's samples are
  counted as `pass_through_samples` and not judged. The contact itself is listed
  (`passed_through`) and judged at its start like any other.
* The bite: a contact that begins while the person takes a bite (`bite`, person/
  bite_transfer.py), between the tool's link and a part of his head, with the robot not
  approaching, is the person's on purpose: "person-caused, intended". Its limit is the
  region's quasi-static force (the face's 65 N), transient or not: a bite presses, it does
  not strike.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lwa4_drake.common.runs import true_runs
from lwa4_drake.person.contact_limits import (
    contact_force,
    effective_mass,
    permissible_force,
    permissible_speed,
    region_of,
)
from lwa4_drake.person.separation_monitor import pair_link, pair_part
from lwa4_drake.robot.arm import Robot
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.robot.limits import joint_limits

#: A robot speed towards a part below this (m/s) is not an approach (the filter's rows hold
#: speeds to about 1e-4 m/s; integration and the hold move the arm by less).
APPROACH_TOLERANCE_M_S = 1e-3
#: The part's closing speed before a contact is its largest over this window (s).
CLOSING_WINDOW_S = 0.2
#: A retreat slower than this (m/s) is no retreat: no joint moves the link away.
RETREAT_FLOOR_M_S = 1e-3
#: Contacts listed in full at most (the counts cover all).
MAX_LISTED_CONTACTS = 50

ROBOT_CAUSED = "robot-caused"
AVOIDABLE = "person-caused, avoidable"
UNAVOIDABLE = "person-caused, unavoidable"
INTENDED = "person-caused, intended"
CAUSES = (ROBOT_CAUSED, AVOIDABLE, UNAVOIDABLE, INTENDED)


@dataclass(frozen=True)
class BiteContacts:
    """Where a contact is the bite's (module docstring): the samples (T,) of the bite, the
    tool's link and the head's parts."""

    samples: np.ndarray
    tool_link: str
    head_parts: frozenset[str]

    def intended(self, i: int, link: str, part: str) -> bool:
        return bool(self.samples[i]) and link == self.tool_link and part in self.head_parts


@dataclass(frozen=True)
class ContactRules:
    """The standard's settings a run is judged by: transient contact allowed at 2F where
    permitted (safety.pfl_transient), the face's feeding cap (m/s), the activation distance
    (m) within which the permissible speeds hold."""

    transient: bool
    face_speed: float
    activation_distance: float

    def limit_speed(self, part: str, robot_mass: float) -> float:
        """The robot's permissible speed towards `part` (m/s)."""
        return permissible_speed(region_of(part), robot_mass, self.transient, self.face_speed)

    def force_limit(self, part: str) -> float | None:
        """The force a contact with `part` may reach (N); None where none is permitted."""
        region = region_of(part)
        return permissible_force(region, self.transient) if region.contact_permitted else None


class ArmAtSample:
    """J_cᵀn̂ and M of the robot `arm` at a logged posture, for any link's critical point."""

    def __init__(self, arm: Robot) -> None:
        self.plant = arm.plant
        self.context = self.plant.CreateDefaultContext()
        self.chain = ChainKinematics(self.plant, self.plant.GetFrameByName(arm.tool_frame))
        self.speed_limits = joint_limits(self.plant).velocity
        self.joint_counts = arm.joint_counts

    def point_jacobian(self, q: np.ndarray, link: str, point: np.ndarray) -> np.ndarray:
        """J_c (3 × n) of `point` on the link named `link` (the joints up to its body move
        it): column j is z_j × (c − o_j). A point of the capsule's surface serves for J_cᵀn̂:
        n̂ᵀ(ω × r n̂) = 0."""
        kinematics = self.chain(q, np.zeros(q.size))
        body = self.joint_counts[link]
        z, m = kinematics.screws[:, :3], kinematics.screws[:, 3:]
        J = np.zeros((3, q.size))
        J[:, :body] = (np.cross(z[:body], point) + m[:body]).T
        return J

    def effective_mass(self, q: np.ndarray, J: np.ndarray, normal: np.ndarray) -> float:
        self.plant.SetPositions(self.context, q)
        return effective_mass(self.plant.CalcMassMatrix(self.context), J, normal)

    def retreat_speed(self, jtu: np.ndarray) -> float:
        """Σᵢ |(J_cᵀn̂)ᵢ| v_max,i: the fastest the point can move away along n̂."""
        return float(np.abs(jtu) @ self.speed_limits)


@dataclass(frozen=True)
class ApproachSpeeds:
    """Per body part (first appearance in the pair keys) at every `stride`-th sample: the
    robot's speed towards the part at its nearest pair, and that pair's permissible speed
    (NaN beyond the activation distance, 0 inside d_s), m/s."""

    t: np.ndarray
    parts: list[str]
    speed: np.ndarray
    limit: np.ndarray


def approach_speeds(t: np.ndarray, q: np.ndarray, capsule: np.ndarray, distance_rate: np.ndarray,
                    obstacle_rate: np.ndarray, points: np.ndarray, directions: np.ndarray,
                    keys: Sequence[str], clearances: np.ndarray, rules: ContactRules,
                    robot: Robot, stride: int = 10) -> ApproachSpeeds:
    """The robot's approach to each part against its power-and-force limit, for a figure
    (the arrays as for monitor_contacts)."""
    arm = ArmAtSample(robot)
    links = [pair_link(key) for key in keys]
    pair_parts = [pair_part(key) for key in keys]
    parts = list(dict.fromkeys(pair_parts))
    samples = np.arange(0, t.size, stride)
    speed = np.full((samples.size, len(parts)), np.nan)
    limit = np.full_like(speed, np.nan)
    for j, part in enumerate(parts):
        pairs = np.array([k for k, name in enumerate(pair_parts) if name == part])
        nearest = pairs[np.argmin(capsule[samples][:, pairs], axis=1)]
        for n, (i, k) in enumerate(zip(samples, nearest, strict=True)):
            speed[n, j] = -(distance_rate[i, k] + obstacle_rate[i, k])
            if capsule[i, k] < clearances[k]:
                limit[n, j] = 0.0
            elif capsule[i, k] < rules.activation_distance:
                J = arm.point_jacobian(q[i], links[k], points[i, k])
                limit[n, j] = rules.limit_speed(part, arm.effective_mass(q[i], J,
                                                                         directions[i, k]))
    return ApproachSpeeds(t[samples], parts, speed, limit)


def monitor_contacts(t: np.ndarray, q: np.ndarray, capsule: np.ndarray, distance_rate: np.ndarray,
                     obstacle_rate: np.ndarray, points: np.ndarray, directions: np.ndarray,
                     keys: Sequence[str], clearances: np.ndarray, part_radii: np.ndarray,
                     rules: ContactRules, robot: Robot, bite: BiteContacts | None = None) -> dict:
    """The run's approach violations and contacts (module docstring) over `robot`'s body-part
    pairs: arrays (T, p) (points, directions (T, p, 3)), keys "LINK/PART", d_s and the parts'
    radii (p,); `bite`: when and where a contact is the bite's."""
    arm = ArmAtSample(robot)
    links = [pair_link(key) for key in keys]
    parts = [pair_part(key) for key in keys]
    robot_speed = -(distance_rate + obstacle_rate)
    passed = _passed_through(capsule, part_radii)
    inside = (capsule < clearances) & (robot_speed > APPROACH_TOLERANCE_M_S)
    violating = (inside & ~passed).any(axis=1)
    worst = {"ratio": 0.0}
    for k, part in enumerate(parts):
        least = rules.limit_speed(part, np.inf)  # the lowest v_max any robot mass gives
        candidates = np.flatnonzero((capsule[:, k] < rules.activation_distance)
                                    & (capsule[:, k] >= clearances[k])
                                    & (robot_speed[:, k] > least))
        for i in candidates:
            J = arm.point_jacobian(q[i], links[k], points[i, k])
            limit = rules.limit_speed(part, arm.effective_mass(q[i], J, directions[i, k]))
            ratio = robot_speed[i, k] / limit if limit > 0 else np.inf
            if ratio > 1.0:
                violating[i] = True
            if ratio > worst["ratio"]:
                worst = {"ratio": float(ratio), "pair": keys[k], "time_s": float(t[i]),
                         "robot_speed_m_s": float(robot_speed[i, k]),
                         "permissible_speed_m_s": float(limit)}
    contacts = []
    for k, part in enumerate(parts):
        for i, end in true_runs(capsule[:, k] < 0.0):
            contact = _contact(arm, t, q, i, k, links[k], part, keys[k], distance_rate,
                               obstacle_rate, robot_speed, points, directions, rules,
                               bite is not None and bite.intended(i, links[k], part))
            contact["duration_s"] = float(t[end - 1] - t[i])
            contact["depth_m"] = float(-capsule[i:end, k].min())
            contact["passed_through"] = bool(passed[i:end, k].any())
            contacts.append(contact)
    contacts.sort(key=lambda c: c["time_s"])
    counts = {cause: sum(c["cause"] == cause for c in contacts) for cause in CAUSES}
    in_contact = (capsule < 0.0).any(axis=1)
    return {"robot_approach_violations": int(violating.sum()),
            "robot_approach_violations_in_contact": int((violating & in_contact).sum()),
            "clearance_rule_violations": int((inside & ~passed).any(axis=1).sum()),
            "samples_within_activation": int((capsule < rules.activation_distance)
                                             .any(axis=1).sum()),
            "pass_through_samples": int(passed.any(axis=1).sum()),
            "worst_approach": worst if worst["ratio"] > 0 else None,
            "contacts": len(contacts), "contacts_by_cause": counts,
            "contact_list": contacts[:MAX_LISTED_CONTACTS]}


def _passed_through(capsule: np.ndarray, part_radii: np.ndarray) -> np.ndarray:
    """(T, p): the samples of each contact from its depth's first exceeding the part's
    radius on (module docstring)."""
    passed = np.zeros(capsule.shape, dtype=bool)
    for k in range(capsule.shape[1]):
        for i, end in true_runs(capsule[:, k] < 0.0):
            through = capsule[i:end, k] < -part_radii[k]
            if through.any():
                passed[i + int(np.argmax(through)):end, k] = True
    return passed


def _contact(arm: ArmAtSample, t, q, i, k, link, part, key, distance_rate, obstacle_rate,
             robot_speed, points, directions, rules: ContactRules, bitten: bool) -> dict:
    """One contact at its first sample i on pair k (module docstring); `bitten`: the bite's
    place and time."""
    J = arm.point_jacobian(q[i], link, points[i, k])
    mass = arm.effective_mass(q[i], J, directions[i, k])
    retreat = arm.retreat_speed(J.T @ directions[i, k])
    window = (t >= t[i] - CLOSING_WINDOW_S) & (t <= t[i])
    closing = float(obstacle_rate[window, k].max())
    relative = max(float(-distance_rate[i, k]), 0.0)
    if robot_speed[i, k] > APPROACH_TOLERANCE_M_S:
        cause = ROBOT_CAUSED
    elif bitten:
        cause = INTENDED
    elif retreat < RETREAT_FLOOR_M_S or closing > retreat:
        cause = UNAVOIDABLE
    else:
        cause = AVOIDABLE
    region = region_of(part)
    limit = region.max_force_n if cause == INTENDED else rules.force_limit(part)
    force = contact_force(region, mass, relative)
    return {"time_s": float(t[i]), "pair": key, "region": region.name, "cause": cause,
            "relative_speed_m_s": relative, "robot_speed_m_s": float(robot_speed[i, k]),
            "part_closing_speed_m_s": closing, "arm_retreat_speed_m_s": retreat,
            "robot_effective_mass_kg": mass, "estimated_force_n": force,
            "force_limit_n": limit,
            "within_force_limit": bool(limit is not None and force <= limit)}
