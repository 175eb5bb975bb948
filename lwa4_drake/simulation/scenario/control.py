"""The scenario's controller: the law (11)-(13), the null-space objective (16)-(18), the
safety filter (control barrier functions), or Drake's differential IK peer in their place."""

from dataclasses import dataclass, field
from enum import Enum

from lwa4_drake.control.law.system import NonlinearTerms, NullSpaceLaw
from lwa4_drake.control.objective.weights import Objective
from lwa4_drake.control.safety.contact_speed import CONTACT_SPEED_TARGET
from lwa4_drake.control.safety.kernels import SPEED_TARGET
from lwa4_drake.geometry.critical_points import DistanceModel
from lwa4_drake.robot.lwa4 import NUM_JOINTS
from lwa4_drake.simulation.scenario.checks import RangeCheck

AXES = ("x", "y", "z")
MIN_CONTROL_PERIOD_S = 1e-5


@dataclass
class GainSpec:
    """The law's gains: scalar diagonal gains of (11) and (13), and integral action.

    Integral action is what a real arm's controller has against a payload or friction its
    model lacks (model_error:); 0 is the paper's law.
    """

    #: K_p of (11) (1/s²).
    kp: float = 200.0
    #: K_v of (11) (1/s).
    kv: float = 200.0
    #: K_N of (13) (1/s): how fast the self-motion tracks the objective's g.
    kn: float = 170.0
    #: K_i (1/s³): integral action on the task error, ẍ_d + K_i ∫e; 0: none.
    ki: float = 0.0
    #: The clamp (m/s²) on the integral's share of the commanded acceleration (anti-windup).
    integral_limit: float = 10.0


@dataclass
class AvoidanceSpec:
    """The null-space objective g (Sections 4.3, 5).

    For the gradient objectives an empty gain is matched to the exponential method: both
    start with the same escape speed on the initially nearest pair,
    k = v_m exp(−d0/λ) / φ_unit(d0) (φ_unit the objective's weight for k = 1).
    """

    #: exponential (17)-(18), the paper's; reciprocal, distance_sum or distance_squared, the
    #: earlier gradient objectives (16).
    objective: str = Objective.EXPONENTIAL.value
    #: v_m of (18) (rad/s): the escape speed at contact; 0 turns avoidance off.
    escape_velocity: float = 20.0
    #: λ (m) of exp(−d/λ): how fast the escape velocity falls off with distance.
    decay_length: float = 1.0
    #: k of (16) for the gradient objectives; empty: matched to v_m at the start.
    gain: float | None = None
    #: The distance (m) the gradient objectives use at or inside contact, where 1/d would
    #: have no floor.
    distance_floor: float = 1e-3
    #: capsule, the exact link capsules, or line, the paper's line model (its drawback 2).
    distance_model: str = DistanceModel.CAPSULE.value
    #: The robot file's links that take part, numbered from the base (1..; the LWA4's paper
    #: links 1..4).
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
    """The task-space law (Section 4) and its options.

    Unset, the law is the corrected one with full N (strict, full): the paper's law with
    gravity-only N lets the self-motion reach the task by millimetres, so a comparison of
    objectives would measure that coupling. The shipped paper scenarios name the paper's
    settings explicitly.
    """

    #: The law's gains.
    gains: GainSpec = field(default_factory=GainSpec)
    #: full (Coriolis and gravity, C q̇ + g) or gravity (g only, the paper's): the N of the
    #: law.
    nonlinear_terms: str = NonlinearTerms.FULL.value
    #: paper, the null-space law (13) as printed, or strict, which adds J⁺J̇Pg so that the
    #: self-motion leaves the task alone (J θ̈_N = 0).
    null_space: str = NullSpaceLaw.STRICT.value
    #: The joints the law moves, numbered from the base; the others are held.
    active_joints: list[int] = field(default_factory=lambda: list(range(1, NUM_JOINTS + 1)))
    #: The tip's position axes the task controls (fewer than the active joints).
    task_axes: list[str] = field(default_factory=lambda: ["x", "y", "z"])
    #: The control period (s): the torque is computed and held for it (the paper: 0.01).
    period: float = 0.001
    #: σ_0: the damped pseudo-inverse takes over when J's smallest singular value falls
    #: below it (control/law/damping.py).
    damping_threshold: float = 0.02
    #: μ_max: the damping at a singular value of 0.
    max_damping: float = 0.02
    #: The time constant (s) of a disturbance observer whose estimate the torque cancels
    #: (control/law/disturbance_observer.py; 0: none, the model is trusted).
    disturbance_observer: float = 0.0
    #: The time constant (s) of the observer's Coulomb level per joint, whose sign turns with
    #: the joint's velocity at once (0: none; needs the observer).
    coulomb_observer: float = 0.0
    #: The time constant (s) of the observer's estimate of a load mass at load_point, which
    #: the controller's and the filter's model then hold (control/law/tool_load.py; 0: none;
    #: needs the observer).
    load_observer: float = 0.0
    #: Where the load observer places the estimated mass (m, in the tool frame: a spoon's
    #: bowl).
    load_point: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.05])
    #: How the controller runs: compiled (the objective, the law and the safety filter as one
    #: block and one compiled call a tick: control/compiled/system.py) or blocks (each a Drake
    #: block, as the design's diagram draws them); the two agree to rounding.
    runtime: str = "compiled"


class Runtime(str, Enum):
    BLOCKS = "blocks"
    COMPILED = "compiled"


class ControllerKind(str, Enum):
    """Which controller drives the arm: ours (11)-(13), or Drake's differential IK peer."""

    TASK_SPACE = "task_space"
    DRAKE_DIFFIK = "drake_diffik"


@dataclass
class DiffIkSpec:
    """Drake's DifferentialInverseKinematicsSystem as a peer (controller: drake_diffik).

    One QP a control period: min cartesian_weight·‖J v − V_d‖² (position axes only)
    + centering_gain·‖v − K(q0 − q)‖² (JointCenteringCost in the task's null space),
    subject to ϕ + ∂ϕ/∂q·v·Δt ≥ safety_distance for every link–obstacle pair nearer
    than influence_distance (CollisionConstraint) and, with joint_velocity_limits,
    the URDF's joint speeds (JointVelocityLimitConstraint). The command is integrated to
    positions and tracked by Drake's InverseDynamicsController (control.gains kp, kv) on the
    same plant.
    """

    #: The LeastSquaresCost's weight on the tip's velocity error: Drake's suggested ~100 lets
    #: the centering cost pull the tip 0.28 m off the path.
    cartesian_weight: float = 1e4
    #: The JointCenteringCost's gain towards q0, in the task's null space.
    centering_gain: float = 1.0
    #: ϕ_s (m) of the CollisionConstraint: the clearance the campaign judges it by.
    safety_distance: float = 0.01
    #: Pairs nearer than this (m) enter the QP.
    influence_distance: float = 0.05
    #: The URDF's joint speeds as a JointVelocityLimitConstraint.
    joint_velocity_limits: bool = True
    #: V_d = k_vx (X_d − X) / Δt.
    k_vx: float = 1.0


@dataclass
class SafetySpec:
    """The safety filter (control/safety/system.py), off by default: the paper has none.

    An exponential control barrier function on h = d − clearance per (link, obstacle) pair
    within activation_distance: ḧ + k1 ḣ + k0 h ≥ 0. The filter changes q̈ as little as
    possible in the metric M + inertia_floor·I; the joint torque limits (the URDF's efforts)
    always take part. With joint_limits the arm's real limits are hard rows that outrank the
    clearance (control/safety/limits.py), and with trajectory.time_scaling the filter also
    chooses the path acceleration. With pfl, power and force limiting (ISO/TS 15066
    Annex A, control/safety/contact_speed.py) bounds the robot's speed towards each body
    region by its permissible speed (Table A.2, person/contact_limits.py).
    """

    #: Put the filter between the controller and the hold.
    enabled: bool = False
    #: d_s (m): the clearance every (link, obstacle) pair keeps.
    clearance: float = 0.01
    #: Pairs farther apart than this (m) add no row.
    activation_distance: float = 0.15
    #: k₀ (1/s²) of the barrier. Stiff gains (2500) keep the clearance to 0.02 mm with the
    #: task untouched where self-motion suffices; soft ones brake early and can drive the
    #: self-motion towards the singularity, but with the path scaling (25) they are what
    #: braking along the path needs, since it must start ṡ²/2a before the boundary.
    k0: float = 2500.0
    #: k₁ (1/s) of the barrier; empty: 2√k0 (critically damped: h returns to the boundary
    #: without oscillating).
    k1: float | None = None
    #: Let the task give way when the null space alone cannot keep the clearance.
    task_may_yield: bool = True
    #: The weight on ‖J Δq̈‖² when the task yields.
    yield_weight: float = 1e3
    #: The URDF's joint speed limits as first-order barriers.
    joint_speed_limits: bool = False
    #: k_v (1/s) of the speed barriers.
    speed_gain: float = 20.0
    #: Without joint_speed_limits, the speed (rad/s) the filter's own motion may reach: a
    #: pinch the self-motion could only escape by spinning a light wrist joint makes the task
    #: yield instead.
    speed_bound: float = 10.0
    #: Added to M in the filter's metric (kg·m²): without it the LWA4's wrist roll
    #: (9e-5 kg·m²) is the cheapest joint to move and is spun up.
    inertia_floor: float = 0.01
    #: The URDF's joint speeds (implies joint_speed_limits) and position range as hard rows
    #: that outrank the clearance and are never dropped; a violated limit row makes the filter
    #: act on its own, and g is saturated at the speed target.
    joint_limits: bool = False
    #: k₀ (1/s²) of the joint position barrier.
    position_k0: float = 16.0
    #: k₁ (1/s) of the joint position barrier, at most speed_gain, so that braking for a
    #: position limit never asks more than the speed rows allow.
    position_k1: float = 8.0
    #: The fraction of the URDF's speeds the speed rows (and g's saturation) aim at.
    speed_target: float = SPEED_TARGET
    #: The weight of the path acceleration's change (s⁻⁴ against the kinetic metric): at 10
    #: the path stalled at a position limit the null space could have resolved, at 1e5 the
    #: null space was spent until the task yielded.
    path_weight: float = 1e3
    #: Z_r (m), the robot's share of ISO/TS 15066's separation: the filter holds every pair's
    #: clearance + robot_margin, against the acceleration the arm does not realize as its
    #: model says (an error ε along a row leaves h ≥ −ε/k0; the perception and model error
    #: guide). The runs are judged on the clearance.
    robot_margin: float = 0.0
    #: Power and force limiting: within the activation distance of a body part, the robot's
    #: own speed towards it stays below its region's permissible speed, and 0 inside the
    #: clearance (needs person.enabled).
    pfl: bool = False
    #: Where a region permits transient contact, allow twice the quasi-static force's speed.
    pfl_transient: bool = True
    #: The face, skull and forehead permit no contact: the robot approaches them at this
    #: speed (m/s) at most (0.06 m/s: the speed at which assistive feeding brings a spoon to
    #: the mouth).
    pfl_face_speed: float = 0.06
    #: The fraction of each region's permissible speed the contact speed rows aim at: below
    #: 1 for the speed the 1 ms hold and an acceleration the arm does not realize add (an
    #: error ε along a first-order row leaves ε/k_v of speed).
    pfl_speed_target: float = CONTACT_SPEED_TARGET
    #: T (s) of the acceleration error the filter measures, the arm's realized q̈ against
    #: the one it commanded; the joint limit rows then hold against it where it pushes a
    #: joint towards its limit (control/safety/acceleration_error.py; 0: none, the model
    #: trusted). Without joint_limits, the speed rows of speed_bound hold against it.
    limit_error_time_constant: float = 0.0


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
    check.choice("control.runtime", c.runtime, Runtime)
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
    if not 0.0 < f.pfl_speed_target <= 1.0:
        check.fail("safety.pfl_speed_target", f"must be in (0, 1], got {f.pfl_speed_target}")
    check.time("safety.limit_error_time_constant", f.limit_error_time_constant)


def check_diffik(k: DiffIkSpec, check: RangeCheck) -> None:
    check.positive("diffik.cartesian_weight", k.cartesian_weight)
    check.non_negative("diffik.centering_gain", k.centering_gain)
    check.non_negative("diffik.safety_distance", k.safety_distance)
    check.positive("diffik.k_vx", k.k_vx)
    if not k.influence_distance > k.safety_distance:
        check.fail("diffik.influence_distance",
                   f"must be > diffik.safety_distance ({k.safety_distance})")
