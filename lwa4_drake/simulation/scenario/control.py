"""The scenario's controller: the law (11)-(13), the null-space objective (16)-(18), the
safety filter (SPEC §7), or Drake's differential IK peer in their place (SPEC §8)."""

from dataclasses import dataclass, field
from enum import Enum

from lwa4_drake.control.law.system import NonlinearTerms, NullSpaceLaw
from lwa4_drake.control.objective.weights import Objective
from lwa4_drake.control.safety.kernels import SPEED_TARGET
from lwa4_drake.geometry.critical_points import DistanceModel
from lwa4_drake.robot.lwa4 import NUM_JOINTS
from lwa4_drake.simulation.scenario.checks import RangeCheck

AXES = ("x", "y", "z")
MIN_CONTROL_PERIOD_S = 1e-5


@dataclass
class GainSpec:
    """Scalar diagonal gains K_p, K_v of (11) and K_N of (13); ki adds integral action on
    the task error (1/s³; 0: none, the paper's law), its share of the commanded acceleration
    clamped at integral_limit (m/s², anti-windup): what a real arm's controller has against
    a payload or friction its model lacks (model_error:)."""

    kp: float = 200.0
    kv: float = 200.0
    kn: float = 170.0
    ki: float = 0.0
    integral_limit: float = 10.0


@dataclass
class AvoidanceSpec:
    """The null-space objective g (Sections 4.3, 5).

    escape_velocity is v_m of (18); decay_length is λ (m). gain is k of (16) for
    the gradient objectives; left empty, it is matched to the exponential method:
    both start with the same escape speed on the initially nearest pair,
    k = v_m exp(−d0/λ) / φ_unit(d0) (φ_unit the objective's weight for k = 1).
    links lists the robot file's links that take part, numbered from the base (1..; the
    LWA4's paper links 1..4).
    """

    objective: str = Objective.EXPONENTIAL.value
    escape_velocity: float = 20.0
    decay_length: float = 1.0
    gain: float | None = None
    distance_floor: float = 1e-3
    distance_model: str = DistanceModel.CAPSULE.value
    links: list[int] = field(default_factory=lambda: [1, 2, 3, 4])
    #: τ (s): a moving obstacle (a body part) is met at the distance it will have after τ
    #: seconds of its own approach (control/objective/kernels.py); 0 is the static law (18).
    look_ahead_time: float = 0.0
    #: Plan a chain of postures along the path before the run, clear of the spheres by a
    #: margin, and pull the null space along it; the path speed is capped to what following
    #: it needs (simulation/posture_plan.py; needs trajectory.time_scaling).
    posture_plan: bool = False
    #: K_q (1/s) of the plan's pull (control/objective/guide.py).
    posture_gain: float = 5.0


@dataclass
class ControlSpec:
    """Controller options (Section 4, SPEC §2-§3).

    Unset, the law is the corrected one with full N (strict, full): the paper's
    law with gravity-only N lets the self-motion reach the task by millimetres,
    so a comparison of objectives would measure that coupling. The shipped
    paper scenarios name the paper's settings explicitly.
    """

    gains: GainSpec = field(default_factory=GainSpec)
    nonlinear_terms: str = NonlinearTerms.FULL.value
    null_space: str = NullSpaceLaw.STRICT.value
    active_joints: list[int] = field(default_factory=lambda: list(range(1, NUM_JOINTS + 1)))
    task_axes: list[str] = field(default_factory=lambda: ["x", "y", "z"])
    period: float = 0.001
    damping_threshold: float = 0.02
    max_damping: float = 0.02
    #: The time constant (s) of a disturbance observer whose estimate the torque cancels
    #: (control/law/disturbance_observer.py; 0: none, the model is trusted).
    disturbance_observer: float = 0.0
    #: The time constant (s) of the observer's Coulomb level per joint, whose sign turns with
    #: the joint's velocity at once (0: none; needs the observer).
    coulomb_observer: float = 0.0
    #: The time constant (s) of the observer's estimate of a load mass at load_point (m, in
    #: the tool frame: a spoon's bowl), which the controller's and the filter's model then
    #: hold (control/law/tool_load.py; 0: none; needs the observer).
    load_observer: float = 0.0
    load_point: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.05])


class ControllerKind(str, Enum):
    """Which controller drives the arm: ours (11)-(13), or Drake's differential IK peer."""

    TASK_SPACE = "task_space"
    DRAKE_DIFFIK = "drake_diffik"


@dataclass
class DiffIkSpec:
    """Drake's DifferentialInverseKinematicsSystem peer (controller: drake_diffik; SPEC §8).

    One QP a control period: min cartesian_weight·|J v − V_d|² (position axes only)
    + centering_gain·|v − K(q0 − q)|² (JointCenteringCost in the task's null space),
    subject to ϕ + ∂ϕ/∂q·v·Δt ≥ safety_distance for every link–obstacle pair nearer
    than influence_distance (CollisionConstraint) and, with joint_velocity_limits,
    |v| ≤ the URDF's joint speeds (JointVelocityLimitConstraint). V_d =
    k_vx·(X_desired − X)/Δt. The command is integrated to positions and tracked by
    Drake's InverseDynamicsController (control.gains kp, kv) on the same plant.
    Weight 1e4: Drake's suggested ~100 lets the centering cost pull the tip 0.28 m
    off the path (SPEC §8). safety_distance is the clearance the campaign judges.
    """

    cartesian_weight: float = 1e4
    centering_gain: float = 1.0
    safety_distance: float = 0.01
    influence_distance: float = 0.05
    joint_velocity_limits: bool = True
    k_vx: float = 1.0


@dataclass
class SafetySpec:
    """The safety filter (control/safety/system.py), off by default: the paper has none.

    Exponential CBF on h = d − clearance per (link, obstacle) pair within
    activation_distance (m): ḧ + k1 ḣ + k0 h >= 0, with k0 (1/s²) and k1 (1/s);
    k1 empty means 2√k0 (critically damped: h returns to the boundary without
    oscillating). The defaults k0 = 2500, k1 = 100 (SPEC §7: stiff gains keep
    the clearance to 0.02 mm with the task untouched where self-motion
    suffices; soft ones brake early and drive the self-motion to the
    singularity). task_may_yield lets the task give way, with yield_weight on
    |J Δq̈|², when the null space alone cannot keep the clearance.
    joint_speed_limits adds the URDF's speed limits as first-order barriers
    with gain speed_gain (1/s); without them, speed_bound (rad/s) bounds the
    joint speeds of the filter's own motion in the same form (so that a pinch
    the self-motion could only escape by spinning a light wrist joint makes the
    task yield instead). The joint torque limits (the URDF efforts) always take
    part. The filter changes q̈ as little as possible in the metric
    M + inertia_floor·I (kg·m²): without the floor the LWA4's wrist roll
    (9e-5 kg·m²) is the cheapest joint to move and is spun up.

    joint_limits makes the arm's real limits hard rows that outrank the clearance
    (issue 19; control/safety/limits.py): the URDF's joint speeds (never dropped;
    joint_speed_limits is then implied) and its position range as a second-order
    barrier with position_k0 (1/s²) and position_k1 (1/s), both triggering the filter; the
    speed rows aim at speed_target times the URDF's speeds (the null-space target too).
    With trajectory.time_scaling the filter also chooses the path acceleration, at
    path_weight on its change (s⁻⁴ against the kinetic metric); SPEC §10 gives soft
    clearance gains (k0 = 25, k1 = 10) for that case, since braking along the path must
    start ṡ²/2a before the boundary.

    pfl adds power and force limiting (ISO/TS 15066 Annex A, issue 20;
    control/safety/contact_speed.py): within the activation distance of a body part the
    robot's own speed towards it stays below its region's permissible speed (Table A.2,
    person/contact_limits.py), twice the quasi-static force's where a transient contact is
    permitted (pfl_transient), and 0 inside the clearance. The face, skull and forehead
    permit no contact: the robot approaches them at pfl_face_speed (m/s) at most (0.06 m/s
    is the speed at which assistive feeding brings a spoon to the mouth, SPEC §11).
    """

    enabled: bool = False
    clearance: float = 0.01
    activation_distance: float = 0.15
    k0: float = 2500.0
    k1: float | None = None
    task_may_yield: bool = True
    yield_weight: float = 1e3
    joint_speed_limits: bool = False
    speed_gain: float = 20.0
    speed_bound: float = 10.0
    inertia_floor: float = 0.01
    joint_limits: bool = False
    position_k0: float = 16.0
    position_k1: float = 8.0
    speed_target: float = SPEED_TARGET
    path_weight: float = 1e3
    #: Z_r (m), the robot's share of ISO/TS 15066's separation: the filter holds every pair's
    #: clearance + robot_margin, against the acceleration the arm does not realize as its
    #: model says (README, "Model error": an error ε along a row leaves h ≥ −ε/k0).
    robot_margin: float = 0.0
    pfl: bool = False
    pfl_transient: bool = True
    pfl_face_speed: float = 0.06


def check_control(c: ControlSpec, check: RangeCheck) -> None:
    for name in ("kp", "kv", "kn"):
        check.positive(f"control.gains.{name}", getattr(c.gains, name))
    check.non_negative("control.gains.ki", c.gains.ki)
    if c.gains.ki >= c.gains.kp * c.gains.kv:
        check.fail("control.gains.ki", f"must be < kp·kv ({c.gains.kp * c.gains.kv:g}) for a "
                                       f"stable error, s³ + kv s² + kp s + ki; got {c.gains.ki}")
    check.positive("control.gains.integral_limit", c.gains.integral_limit)
    check.choice("control.nonlinear_terms", c.nonlinear_terms, NonlinearTerms)
    check.choice("control.null_space", c.null_space, NullSpaceLaw)
    check.positive("control.period", c.period)
    if c.period < MIN_CONTROL_PERIOD_S:
        check.fail("control.period", f"must be >= {MIN_CONTROL_PERIOD_S:g} s, got {c.period}")
    check.non_negative("control.disturbance_observer", c.disturbance_observer)
    if 0 < c.disturbance_observer < c.period:
        check.fail("control.disturbance_observer", f"must be 0 (off) or >= control.period "
                                                   f"({c.period}), got {c.disturbance_observer}")
    for key in ("coulomb_observer", "load_observer"):
        value = getattr(c, key)
        check.non_negative(f"control.{key}", value)
        if value > 0 and not c.disturbance_observer > 0:
            check.fail(f"control.{key}", "needs control.disturbance_observer")
        if 0 < value < c.period:
            check.fail(f"control.{key}", f"must be 0 (off) or >= control.period "
                                         f"({c.period}), got {value}")
    check.vector("control.load_point", c.load_point, 3)
    check.positive("control.damping_threshold", c.damping_threshold)
    check.non_negative("control.max_damping", c.max_damping)
    check.distinct("control.active_joints", c.active_joints, range(1, NUM_JOINTS + 1),
                   f"must be distinct joints from 1 to {NUM_JOINTS}")
    check.distinct("control.task_axes", c.task_axes, AXES, "must be distinct axes among x, y, z")
    if len(c.task_axes) >= len(c.active_joints):
        check.fail("control.task_axes",
                   "need fewer task axes than active joints (a redundant task)")


def check_avoidance(a: AvoidanceSpec, link_count: int, check: RangeCheck) -> None:
    check.choice("avoidance.objective", a.objective, Objective)
    check.choice("avoidance.distance_model", a.distance_model, DistanceModel)
    check.non_negative("avoidance.escape_velocity", a.escape_velocity)
    check.positive("avoidance.decay_length", a.decay_length)
    check.positive("avoidance.distance_floor", a.distance_floor)
    if a.gain is not None:
        check.non_negative("avoidance.gain", a.gain)
    check.non_negative("avoidance.look_ahead_time", a.look_ahead_time)
    check.non_negative("avoidance.posture_gain", a.posture_gain)
    numbers = list(range(1, link_count + 1))
    check.distinct("avoidance.links", a.links, numbers,
                   f"must be distinct links of the robot among {numbers}", may_be_empty=True)


def check_safety(f: SafetySpec, check: RangeCheck) -> None:
    check.non_negative("safety.clearance", f.clearance)
    check.positive("safety.activation_distance", f.activation_distance)
    check.non_negative("safety.robot_margin", f.robot_margin)
    if f.activation_distance <= f.clearance + f.robot_margin:
        check.fail("safety.activation_distance", f"must be > safety.clearance + "
                                                 f"safety.robot_margin "
                                                 f"({f.clearance + f.robot_margin:g})")
    check.positive("safety.k0", f.k0)
    if f.k1 is not None:
        check.positive("safety.k1", f.k1)
    check.positive("safety.yield_weight", f.yield_weight)
    check.positive("safety.speed_gain", f.speed_gain)
    check.non_negative("safety.inertia_floor", f.inertia_floor)
    check.positive("safety.speed_bound", f.speed_bound)
    check.positive("safety.position_k0", f.position_k0)
    check.positive("safety.position_k1", f.position_k1)
    if not 0.0 < f.speed_target <= 1.0:
        check.fail("safety.speed_target", f"must be in (0, 1], got {f.speed_target}")
    if f.joint_limits and f.position_k1 > f.speed_gain:
        check.fail("safety.position_k1", f"must be <= safety.speed_gain ({f.speed_gain}): a "
                                         "stiffer position barrier fights the speed rows")
    check.positive("safety.path_weight", f.path_weight)
    check.positive("safety.pfl_face_speed", f.pfl_face_speed)


def check_diffik(k: DiffIkSpec, check: RangeCheck) -> None:
    check.positive("diffik.cartesian_weight", k.cartesian_weight)
    check.non_negative("diffik.centering_gain", k.centering_gain)
    check.non_negative("diffik.safety_distance", k.safety_distance)
    check.positive("diffik.k_vx", k.k_vx)
    if not k.influence_distance > k.safety_distance:
        check.fail("diffik.influence_distance",
                   f"must be > diffik.safety_distance ({k.safety_distance})")
