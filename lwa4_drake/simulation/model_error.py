"""Model error: what the plant simulates and the controller does not know. Each
error goes into the plant or into a signal, never into the controller's model: the
controller computes M, N from the URDF's parameters (robot/dynamics.py) and the filter takes
them from it.

* A payload at the tool (a point mass at payload_com in the tool frame) and a scale on every
  link's mass and inertia: parameters of the simulated plant's context (set_plant_errors).
* Viscous and Coulomb friction at every joint (JointFriction), and Gaussian torque noise held
  over each control period (TorqueNoise: period k's from the generator seeded (NOISE_SEED,
  k), so a run is reproducible in any process, as a station's is beside the in-process
  run; Drake's RandomSource takes each instance's seed from a process-wide counter):
  generalized forces applied to the plant (add_joint_disturbances).
* Encoders of finite resolution: the controller, the objective and the filter read
  q rounded to it (the logs keep the truth; measured_state).
* A control delay of whole periods: the torque passes a DiscreteTimeDelay before the hold.
  The hold samples the delay's output as it was before their common update, so Drake's
  DiscreteTimeDelay of m steps is m + 1 periods in front of it: d periods take d − 1 steps.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, SpatialInertia
from pydrake.systems.framework import (
    BasicVector,
    DiagramBuilder,
    LeafSystem,
    OutputPort,
)
from pydrake.systems.primitives import Adder, DiscreteTimeDelay

from lwa4_drake.common.caching import declare_scratch_plant_context
from lwa4_drake.control.law.tool_load import ToolLoad
from lwa4_drake.simulation.scenario import Scenario

#: The torque noise's seed (TorqueNoise).
NOISE_SEED = 15066


def set_plant_errors(plant: MultibodyPlant, plant_context, model: ModelInstanceIndex,
                     scenario: Scenario) -> None:
    """The payload and the mass scale, on the simulated plant's context."""
    e = scenario.model_error
    if e.mass_scale != 1.0:
        for index in plant.GetBodyIndices(model):
            body = plant.get_body(index)
            inertia = body.CalcSpatialInertiaInBodyFrame(plant_context)
            body.SetSpatialInertiaInBodyFrame(plant_context, SpatialInertia(
                inertia.get_mass() * e.mass_scale, inertia.get_com(),
                inertia.get_unit_inertia()))
    if e.payload_mass > 0:
        ToolLoad(plant, plant.GetFrameByName(scenario.arm.tool_frame, model),
                 e.payload_com).add_mass(plant_context, e.payload_mass)


class JointFriction(LeafSystem):
    """Viscous and Coulomb friction at every joint, sampled every control period and held
    (as the torque is): τ_f = −sign(q̇) min(b |q̇| + τ_c, M_ii |q̇| / h) from the plant's state
    [q; q̇]. The cap is friction's own nature, it stops a joint but never reverses it; it is
    also what keeps the light wrist (9e-5 kg·m², no rotor inertia in the URDF) integrable:
    uncapped, b = 0.5 N·m·s/rad alone would reverse it within a 1 ms step."""

    def __init__(self, plant: MultibodyPlant, viscous: float, coulomb: float,
                 period: float) -> None:
        super().__init__()
        n = plant.num_velocities()
        state = self.DeclareVectorInputPort("plant_state", 2 * n)
        scratch = declare_scratch_plant_context(self, plant)
        held = self.DeclareDiscreteState(n)

        def update(context, discrete_state) -> None:
            x = state.Eval(context)
            plant_context = scratch.Eval(context)
            plant.SetPositionsAndVelocities(plant_context, x)
            speed = np.abs(x[n:])
            stopping = np.diag(plant.CalcMassMatrix(plant_context)) * speed / period
            discrete_state.set_value(-np.sign(x[n:]) * np.minimum(viscous * speed + coulomb,
                                                                  stopping))

        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, update)
        self.DeclareStateOutputPort("friction_torque", held)


class TorqueNoise(LeafSystem):
    """Gaussian noise of σ = `sigma` (N·m) at each of n joints, drawn every `period` and
    held: period k's from the generator seeded (NOISE_SEED, k)."""

    def __init__(self, n: int, sigma: float, period: float) -> None:
        super().__init__()
        held = self.DeclareDiscreteState(n)

        def update(context, discrete_state) -> None:
            k = round(context.get_time() / period)
            discrete_state.set_value(np.random.default_rng([NOISE_SEED, k]).normal(0.0, sigma, n))

        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, update)
        self.DeclareStateOutputPort("torque_noise", held)


class QuantizedState(LeafSystem):
    """[round(q / r) r; q̇] of the plant's state: what encoders of resolution r report."""

    def __init__(self, n: int, resolution: float) -> None:
        super().__init__()
        state = self.DeclareVectorInputPort("plant_state", 2 * n)

        def calc(context, out: BasicVector) -> None:
            x = state.Eval(context).copy()
            x[:n] = np.round(x[:n] / resolution) * resolution
            out.SetFromVector(x)

        self.DeclareVectorOutputPort("measured_state", 2 * n, calc)


def add_joint_disturbances(builder: DiagramBuilder, plant: MultibodyPlant, state: OutputPort,
                           scenario: Scenario) -> None:
    """Friction and torque noise into the plant's applied generalized force, if any."""
    e, n = scenario.model_error, plant.num_velocities()
    forces = []
    if e.friction:
        friction = builder.AddNamedSystem("joint_friction", JointFriction(
            plant, e.viscous_friction, e.coulomb_friction, scenario.control.period))
        builder.Connect(state, friction.get_input_port())
        forces.append(friction.get_output_port())
    if e.torque_noise > 0:
        forces.append(builder.AddNamedSystem("torque_noise", TorqueNoise(
            n, e.torque_noise, scenario.control.period)).get_output_port())
    if not forces:
        return
    total = builder.AddNamedSystem("joint_disturbance", Adder(len(forces), n))
    for i, port in enumerate(forces):
        builder.Connect(port, total.get_input_port(i))
    builder.Connect(total.get_output_port(), plant.get_applied_generalized_force_input_port())


def measured_state(builder: DiagramBuilder, state: OutputPort, n: int,
                   scenario: Scenario) -> OutputPort:
    """The state the control reads: the encoders' with a resolution, else the plant's."""
    resolution = scenario.model_error.encoder_resolution
    if resolution <= 0:
        return state
    encoders = builder.AddNamedSystem("encoders", QuantizedState(n, resolution))
    builder.Connect(state, encoders.get_input_port())
    return encoders.get_output_port()


def delayed(builder: DiagramBuilder, torque: OutputPort, n: int,
            scenario: Scenario) -> OutputPort:
    """The torque `control_delay` periods late, or as it is: the command computed at t_k is
    held over [t_k+d, t_k+d+1) (zero before t_d), as the LCM station applies it."""
    periods = scenario.model_error.control_delay
    if periods == 0:
        return torque
    delay = builder.AddNamedSystem("control_delay", DiscreteTimeDelay(
        scenario.control.period, periods - 1, n))
    builder.Connect(torque, delay.get_input_port())
    return delay.get_output_port()
