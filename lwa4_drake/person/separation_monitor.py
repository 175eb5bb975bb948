"""ISO/TS 15066 speed-and-separation monitoring (SSM) of a logged run: post-processing only.

ISO/TS 15066:2016, clause 5.5.4, asks that the separation d between robot and person never
fall below the protective separation distance

    S_p(t0) = S_h + S_r + S_s + C + Z_d + Z_r,
    S_h = v_h (T_r + T_s)   the person's directed speed towards the robot x (reaction + stop),
    S_r = v_r T_r           the robot's directed speed towards the person x reaction time,
    S_s                     the robot's stopping distance,
    C                       intrusion distance (ISO 13855), Z_d, Z_r position uncertainties
                            of the person (sensing) and of the robot.

Here d is the exact signed distance between a link capsule and a body-part capsule, per
(link, part) pair and per sample, as the run logged it; the directed speeds are the pair's
logged closing speeds. Only approach counts: v = max(0, speed), so a receding body never
lowers S_p below its constant terms (the standard's speeds are speeds *towards*). For the
guidance behind the terms see J. A. Marvel, R. Norcross, "Implementing speed and
separation monitoring in collaborative robot workcells", Robot. Comput.-Integr. Manuf. 44
(2017) 144-155.

Stopping model (a model from the URDF's limits, not a measured stopping time): at a stop
request every joint brakes at the largest rate its effort limit leaves after holding gravity,

    alpha_j(q) = (f tau_max,j - |tau_g,j(q)|) / (M_jj(q) + J_r,j),     T_s = max_j |qdot_j| / alpha_j,

with M the mass matrix (its diagonal only: coupling is ignored, so this is an estimate),
f the share of the effort given to braking and J_r a reflected drive inertia (default 0:
the URDF has none). The critical point decelerates uniformly from v_r, so S_s = v_r T_s / 2.
With the URDF as shipped T_s is of the order of milliseconds: without rotor inertia, drive
delays and brake engagement this is far shorter than a real LWA4's stop (ISO 10218-1 asks
the manufacturer for measured stopping times; use them, or `reflected_inertia`, for a
real arm). alpha_j is floored at `min_deceleration`, and samples where the effort cannot
even hold gravity are flagged (`effort_short`).

This is an analysis of a simulated run, not a certified safety function.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from lwa4_drake.robot.limits import joint_limits


@dataclass(frozen=True)
class MonitorParameters:
    """The constants of S_p and of the stopping model (SI units)."""

    #: T_r (s): from the person's intrusion to the robot's stop command (sensing, processing,
    #: controller cycle). ASSUMPTION: 0.1 s, a typical figure for a safety-rated monitoring
    #: system with its controller cycle; take the installed system's value.
    reaction_time: float = 0.1
    #: v_h (m/s): None = each part's directed speed from the prescribed motion (logged per
    #: pair). A number replaces it for every part: ISO/TS 15066 allows ISO 13855's
    #: 1.6 m/s when the person's speed is not monitored (ISO 13855 uses 2.0 m/s for a
    #: hand/arm approach at short distance).
    human_speed: float | None = None
    #: C (m), ISO 13855's intrusion distance (reach past a detection plane): 0, since d is
    #: measured to the body's own capsules, not to a detection plane.
    intrusion_distance: float = 0.0
    #: Z_d (m): the person's position uncertainty. ASSUMPTION: 20 mm, the order of a body
    #: tracker's error.
    human_uncertainty: float = 0.02
    #: Z_r (m): the robot's position uncertainty at its surface. ASSUMPTION: 1 mm; the
    #: simulated state is exact, so this stands for the real arm's encoder resolution,
    #: link compliance and the capsules' fit to its links.
    robot_uncertainty: float = 0.001
    #: f: share of each joint's URDF effort limit available for braking (1: all of it).
    braking_effort_fraction: float = 1.0
    #: J_r (kg m^2): inertia added to each M_jj (one value, or one per joint): a drive's
    #: rotor inertia times its gear ratio squared. 0: the URDF's links only.
    reflected_inertia: float | tuple[float, ...] = 0.0
    #: Floor on alpha_j (rad/s^2) so T_s stays finite where effort cannot hold gravity.
    min_deceleration: float = 0.01

    def __post_init__(self) -> None:
        lengths = {"reaction_time": self.reaction_time,
                   "intrusion_distance": self.intrusion_distance,
                   "human_uncertainty": self.human_uncertainty,
                   "robot_uncertainty": self.robot_uncertainty}
        for name, value in lengths.items():
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be finite and >= 0, not {value!r}")
        if self.human_speed is not None and not (np.isfinite(self.human_speed)
                                                 and self.human_speed >= 0):
            raise ValueError(f"human_speed must be None or >= 0, not {self.human_speed!r}")
        if not 0 < self.braking_effort_fraction <= 1:
            raise ValueError("braking_effort_fraction must be in (0, 1]")
        if np.any(np.asarray(self.reflected_inertia, dtype=float) < 0):
            raise ValueError("reflected_inertia must be >= 0")
        if not (np.isfinite(self.min_deceleration) and self.min_deceleration > 0):
            raise ValueError("min_deceleration must be > 0")


def _check_plant(plant: MultibodyPlant, q: np.ndarray) -> None:
    if plant.num_positions() != plant.num_velocities() or plant.num_positions() != q.shape[1]:
        raise ValueError(f"plant has {plant.num_positions()} positions and "
                         f"{plant.num_velocities()} velocities; q has {q.shape[1]} columns")
    if plant.num_actuators() != plant.num_velocities():  # joint_limits' efforts: one a joint
        raise ValueError("every joint needs an actuator with an effort limit")


def braking_deceleration(plant: MultibodyPlant, q: np.ndarray, *,
                         braking_effort_fraction: float = 1.0,
                         reflected_inertia: float | tuple[float, ...] = 0.0,
                         min_deceleration: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """alpha_j(q) (T, n) of the module's stopping model, and where the braking effort
    cannot even hold gravity (T, n bool; there alpha_j is `min_deceleration`).

    Drake's CalcGravityGeneralizedForces gives tau_g on the right-hand side of
    M qddot + C = tau_g + tau: holding torque -tau_g, of magnitude |tau_g|."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    _check_plant(plant, q)
    effort = braking_effort_fraction * joint_limits(plant).effort
    added = np.broadcast_to(np.asarray(reflected_inertia, dtype=float), effort.shape)
    context = plant.CreateDefaultContext()
    available = np.empty_like(q)
    inertia = np.empty_like(q)
    for k, q_k in enumerate(q):
        plant.SetPositions(context, q_k)
        available[k] = effort - np.abs(plant.CalcGravityGeneralizedForces(context))
        inertia[k] = np.diag(plant.CalcMassMatrix(context)) + added
    short = available <= 0
    alpha = np.maximum(np.where(short, 0.0, available) / inertia, min_deceleration)
    return alpha, short


def stopping_time(plant: MultibodyPlant, q: np.ndarray, qdot: np.ndarray,
                  **stopping_model) -> np.ndarray:
    """T_s (T,) = max_j |qdot_j| / alpha_j(q) (s); `stopping_model`: the keywords of
    `braking_deceleration`. Zero at rest."""
    qdot = np.atleast_2d(np.asarray(qdot, dtype=float))
    alpha, _ = braking_deceleration(plant, q, **stopping_model)
    if qdot.shape != alpha.shape:
        raise ValueError(f"qdot has shape {qdot.shape}, q {alpha.shape}")
    return (np.abs(qdot) / alpha).max(axis=1, initial=0.0)


def pair_part(key: str) -> str:
    """The body part (or obstacle) of a pair key "LINK/PART"."""
    return key.split("/", 1)[1] if "/" in key else key


def pair_link(key: str) -> str:
    """The link's name in a pair key "LINK/PART" (the LWA4's link1..link4)."""
    return key.split("/", 1)[0]


@dataclass(frozen=True)
class SeparationMonitor:
    """S_p and the margins of one run. Pair arrays are (T, p) in `pair_keys` order, part
    arrays (T, n_parts) in `parts` order (first appearance in `pair_keys`)."""

    parameters: MonitorParameters
    t: np.ndarray
    pair_keys: list[str]
    separation: np.ndarray
    protective_distance: np.ndarray
    #: The speed-dependent terms of S_p (m), per pair: S_h, S_r, S_s.
    human_term: np.ndarray
    robot_term: np.ndarray
    stopping_distance: np.ndarray
    #: v_h, v_r actually used (>= 0).
    human_speed: np.ndarray
    robot_speed: np.ndarray
    #: T_s (T,), and T_s had every joint moved at its URDF speed limit (T,).
    stopping_time: np.ndarray
    stopping_time_at_speed_limit: np.ndarray
    #: max_j |qdot_j| / (URDF speed limit)_j (T,): > 1 when the run exceeded a limit.
    joint_speed_ratio: np.ndarray
    #: (T, 7): the braking effort cannot hold gravity at that joint (alpha floored).
    effort_short: np.ndarray
    parts: list[str]
    part_separation: np.ndarray
    part_margin: np.ndarray
    #: The constant terms C + Z_d + Z_r (m).
    constant_terms: float

    @property
    def margin(self) -> np.ndarray:
        """d - S_p per pair (T, p); negative: below the protective distance."""
        return self.separation - self.protective_distance

    @property
    def part_protective_distance(self) -> np.ndarray:
        """part_separation - part_margin (T, n_parts): the protective distance that the
        part's least separation must keep for every pair of the part to keep its own; the
        part's separation is below it exactly when some pair is below its S_p."""
        return self.part_separation - self.part_margin


def monitor_separation(t: np.ndarray, q: np.ndarray, qdot: np.ndarray, separation: np.ndarray,
                       robot_speed: np.ndarray, human_speed: np.ndarray, pair_keys: list[str],
                       parameters: MonitorParameters, plant: MultibodyPlant) -> SeparationMonitor:
    """S_p per pair and sample, and the margins d - S_p per pair and per body part.

    `robot_speed`, `human_speed` (T, p): directed speeds towards the other body (m/s,
    positive = approaching); `plant`: the run's arm alone (robot/arm.py's Robot.plant)."""
    t = np.asarray(t, dtype=float).ravel()
    q, qdot = (np.asarray(a, dtype=float).reshape(t.size, -1) for a in (q, qdot))
    pair_keys = [str(key) for key in pair_keys]
    shape = (t.size, len(pair_keys))
    d, v_r, v_h = (np.asarray(a, dtype=float).reshape(shape)
                   for a in (separation, robot_speed, human_speed))
    p = parameters
    alpha, short = braking_deceleration(
        plant, q, braking_effort_fraction=p.braking_effort_fraction,
        reflected_inertia=p.reflected_inertia, min_deceleration=p.min_deceleration)
    t_s = (np.abs(qdot) / alpha).max(axis=1, initial=0.0)
    speed_limit = plant.GetVelocityUpperLimits()
    v_r = np.maximum(v_r, 0.0)
    v_h = np.full(shape, p.human_speed) if p.human_speed is not None else np.maximum(v_h, 0.0)
    s_h = v_h * (p.reaction_time + t_s)[:, None]
    s_r = v_r * p.reaction_time
    s_s = v_r * t_s[:, None] / 2
    constant = p.intrusion_distance + p.human_uncertainty + p.robot_uncertainty
    s_p = s_h + s_r + s_s + constant
    parts = list(dict.fromkeys(pair_part(key) for key in pair_keys))
    columns = [[k for k, key in enumerate(pair_keys) if pair_part(key) == part]
               for part in parts]
    margin = d - s_p
    part_separation = np.stack([d[:, c].min(axis=1) for c in columns], axis=1) \
        if parts else np.zeros((t.size, 0))
    part_margin = np.stack([margin[:, c].min(axis=1) for c in columns], axis=1) \
        if parts else np.zeros((t.size, 0))
    return SeparationMonitor(
        parameters=p, t=t, pair_keys=pair_keys, separation=d, protective_distance=s_p,
        human_term=s_h, robot_term=s_r, stopping_distance=s_s, human_speed=v_h,
        robot_speed=v_r, stopping_time=t_s,
        stopping_time_at_speed_limit=(speed_limit / alpha).max(axis=1, initial=0.0),
        joint_speed_ratio=(np.abs(qdot) / speed_limit).max(axis=1, initial=0.0),
        effort_short=short, parts=parts, part_separation=part_separation,
        part_margin=part_margin, constant_terms=float(constant))


def _worst(t: np.ndarray, margin: np.ndarray) -> tuple[float | None, float | None]:
    if margin.size == 0:
        return None, None
    k = int(np.argmin(margin))
    return float(margin[k]), float(t[k])


def separation_metrics(result: SeparationMonitor) -> dict:
    """JSON-ready summary: per part and overall time below S_p (sample count x median dt),
    worst margin d - S_p and when, least separation; the parameters used."""
    t = result.t
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    below = result.part_margin < 0
    parts = {}
    for i, part in enumerate(result.parts):
        worst, when = _worst(t, result.part_margin[:, i])
        parts[part] = {
            "time_below_protective_distance_s": float(below[:, i].sum() * dt),
            "worst_margin_m": worst,
            "time_of_worst_margin_s": when,
            "min_separation_m": float(result.part_separation[:, i].min()) if t.size else None,
        }
    worst_part = min(parts, key=lambda part: parts[part]["worst_margin_m"]) \
        if parts and t.size else None
    return {
        "standard": "ISO/TS 15066:2016 5.5.4 (post-processing of a simulated run; "
                    "not a certified safety function)",
        "time_below_protective_distance_s": float(below.any(axis=1).sum() * dt),
        "worst_margin_m": parts[worst_part]["worst_margin_m"] if worst_part else None,
        "time_of_worst_margin_s": parts[worst_part]["time_of_worst_margin_s"]
        if worst_part else None,
        "worst_part": worst_part,
        "max_protective_distance_m": float(result.protective_distance.max())
        if result.protective_distance.size else None,
        "max_stopping_time_s": float(result.stopping_time.max()) if t.size else None,
        "max_stopping_time_at_speed_limit_s": float(result.stopping_time_at_speed_limit.max())
        if t.size else None,
        "max_joint_speed_ratio": float(result.joint_speed_ratio.max()) if t.size else None,
        "samples_effort_cannot_hold_gravity": int(result.effort_short.any(axis=1).sum()),
        "sample_spacing_s": dt,
        "parts": parts,
        "parameters": {key: list(value) if isinstance(value, tuple) else value
                       for key, value in asdict(result.parameters).items()},
    }
