"""The scenario's model error: what the plant simulates and the controller does not know
(simulation/model_error.py, issue 21). Every default is "no error", and then nothing of it
is built."""

from dataclasses import dataclass, field

from lwa4_drake.simulation.scenario.checks import RangeCheck

#: Bounds (our choices): the LWA4's rated payload is 3-6 kg in Schunk's data sheets; a
#: tenfold error of the link masses is no longer a model error.
MAX_PAYLOAD_KG = 6.0
MASS_SCALE_RANGE = (0.5, 2.0)
MAX_DELAY_PERIODS = 100


@dataclass
class ModelErrorSpec:
    """A payload of payload_mass (kg) at payload_com (m, in the tool frame: a spoon's food
    5 cm out); every link's mass and inertia times mass_scale; with friction, viscous
    (N·m·s/rad) and Coulomb (N·m) friction at every joint (our choices: 0.5 and 1 N·m are
    some 1-5 % of the LWA4's efforts, the order of a harmonic drive's friction); Gaussian torque noise of torque_noise (N·m, per joint and control period);
    joint encoders of encoder_resolution (rad; 0: exact); the torque applied control_delay
    whole control periods late."""

    payload_mass: float = 0.0
    payload_com: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.05])
    mass_scale: float = 1.0
    friction: bool = False
    viscous_friction: float = 0.5
    coulomb_friction: float = 1.0
    torque_noise: float = 0.0
    encoder_resolution: float = 0.0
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
    low, high = MASS_SCALE_RANGE
    if not low <= e.mass_scale <= high:
        check.fail("model_error.mass_scale", f"must be within {low}..{high}, got {e.mass_scale}")
    check.non_negative("model_error.viscous_friction", e.viscous_friction)
    check.non_negative("model_error.coulomb_friction", e.coulomb_friction)
    check.non_negative("model_error.torque_noise", e.torque_noise)
    check.non_negative("model_error.encoder_resolution", e.encoder_resolution)
    if not 0 <= e.control_delay <= MAX_DELAY_PERIODS:
        check.fail("model_error.control_delay", f"must be within 0..{MAX_DELAY_PERIODS} "
                                                f"periods, got {e.control_delay}")
