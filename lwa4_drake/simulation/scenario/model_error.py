"""The scenario's model error: what the plant simulates and the controller does not know
(simulation/model_error.py). Every default is "no error", and then nothing of it is built."""

from dataclasses import dataclass, field

from lwa4_drake.simulation.scenario.checks import RangeCheck

#: Bounds (our choices): the LWA4's rated payload is 3-6 kg in Schunk's data sheets; a
#: tenfold error of the link masses is no longer a model error.
MAX_PAYLOAD_KG = 6.0
MASS_SCALE_RANGE = (0.5, 2.0)
MAX_DELAY_PERIODS = 100


@dataclass
class ModelErrorSpec:
    """The plant as it is: each error goes into the plant or a signal, never into the
    controller's model.

    The friction levels are our choices: 0.5 N·m·s/rad and 1 N·m are some 1-5 % of the
    LWA4's efforts, the order of a harmonic drive's friction.
    """

    #: A point mass (kg) at the tool, which the controller does not know.
    payload_mass: float = 0.0
    #: Where the payload sits (m, in the tool frame: a spoon's food 5 cm out).
    payload_com: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.05])
    #: Every link's mass and inertia times this.
    mass_scale: float = 1.0
    #: Viscous and Coulomb friction at every joint, sampled each period and capped so that it
    #: stops a joint but never reverses it.
    friction: bool = False
    #: With friction, the viscous coefficient (N·m·s/rad).
    viscous_friction: float = 0.5
    #: With friction, the Coulomb level (N·m).
    coulomb_friction: float = 1.0
    #: Gaussian torque noise (N·m, per joint), held over each control period.
    torque_noise: float = 0.0
    #: The control reads q rounded to this (rad; 0: exact); the logs keep the truth.
    encoder_resolution: float = 0.0
    #: d whole control periods: the command of t_k is held over [t_k+d, t_k+d+1), zero
    #: before (over LCM the station applies it the same way).
    control_delay: int = 0

    @property
    def any(self) -> bool:
        """Whether any error is on."""
        return (self.payload_mass > 0 or self.mass_scale != 1.0 or self.friction
                or self.torque_noise > 0 or self.encoder_resolution > 0
                or self.control_delay > 0)


def check_model_error(e: ModelErrorSpec, check: RangeCheck) -> None:
    check.non_negative("model_error.payload_mass", e.payload_mass)
    if e.payload_mass > MAX_PAYLOAD_KG:
        check.fail("model_error.payload_mass", f"must be <= {MAX_PAYLOAD_KG} kg, got "
                                               f"{e.payload_mass}")
    check.vector("model_error.payload_com", e.payload_com, 3)
    check.finite("model_error.mass_scale", e.mass_scale)
    if not MASS_SCALE_RANGE[0] <= e.mass_scale <= MASS_SCALE_RANGE[1]:
        check.fail("model_error.mass_scale", f"must be within {MASS_SCALE_RANGE[0]}.."
                                             f"{MASS_SCALE_RANGE[1]}, got {e.mass_scale}")
    check.non_negative("model_error.viscous_friction", e.viscous_friction)
    check.non_negative("model_error.coulomb_friction", e.coulomb_friction)
    check.non_negative("model_error.torque_noise", e.torque_noise)
    check.non_negative("model_error.encoder_resolution", e.encoder_resolution)
    if not 0 <= e.control_delay <= MAX_DELAY_PERIODS:
        check.fail("model_error.control_delay", f"must be within 0..{MAX_DELAY_PERIODS} "
                                                f"periods, got {e.control_delay}")
