"""Model error: a payload the controller does not know sags the tip as its
gravity says, integral action removes the sag, friction stops a joint without reversing it,
and with no error the diagram holds none of the blocks."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Integrator,
    LogVectorOutput,
    ZeroOrderHold,
)

from lwa4_drake.common.errors import ScenarioError
from lwa4_drake.control.law.disturbance_observer import DisturbanceObserver
from lwa4_drake.robot.lwa4 import TOOL_FRAME, arm_plant, default_joint_limits, q0
from lwa4_drake.simulation.diagram import build_diagram
from lwa4_drake.simulation.model_error import JointFriction, delayed
from lwa4_drake.simulation.scenario import load_scenario, scenario_from_document
from lwa4_drake.simulation.simulate import simulate

PAYLOAD = ["model_error.payload_mass=0.3", "duration=10"]


def _sag(q: np.ndarray, mass: float, com: np.ndarray, kp: float) -> np.ndarray:
    """e = x_d − x at rest under an unmodelled payload: its gravity torque τ accelerates the
    tip by J M⁻¹ τ, which K_p e must cancel."""
    plant = arm_plant()
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    tool = plant.GetFrameByName(TOOL_FRAME)
    world = plant.world_frame()
    J_payload, J_tip = (plant.CalcJacobianTranslationalVelocity(
        context, JacobianWrtVariable.kV, tool, point, world, world) for point in (com, np.zeros(3)))
    tau = J_payload.T @ np.array([0.0, 0.0, -9.81 * mass])
    return -J_tip @ np.linalg.solve(plant.CalcMassMatrix(context), tau) / kp


def test_an_unknown_payload_sags_the_tip_by_its_gravity_and_integral_action_removes_it():
    sagging = simulate(load_scenario("benchmark", PAYLOAD))
    expected = _sag(sagging.q[-1], 0.3, np.array([0.0, 0.0, 0.05]), 200.0)
    assert sagging.task_error[-1, 2] > 0.03  # 3 cm and more below the path's end
    assert sagging.task_error[-1, 2] == pytest.approx(expected[2], rel=0.15)
    held = simulate(load_scenario("benchmark", [*PAYLOAD, "control.gains.ki=2000"]))
    assert np.linalg.norm(held.task_error[-1]) < 1e-3


def test_friction_stops_a_joint_and_never_reverses_it():
    plant = arm_plant()
    period = 1e-3
    friction = JointFriction(plant, 0.5, 1.0, period)
    context = friction.CreateDefaultContext()
    q = np.array([0.3, 0.6, -0.4, 1.1, 0.2, -0.5, 0.4])
    qdot = np.array([0.5, -0.2, 0.0, 1.0, -0.3, 2e-3, -1e-4])
    friction.get_input_port().FixValue(context, np.concatenate([q, qdot]))
    tau = friction.EvalUniquePeriodicDiscreteUpdate(context).get_vector().value()
    plant_context = plant.CreateDefaultContext()
    plant.SetPositions(plant_context, q)
    stopping = np.diag(plant.CalcMassMatrix(plant_context)) * np.abs(qdot) / period
    assert np.allclose(tau, -np.sign(qdot) * np.minimum(0.5 * np.abs(qdot) + 1.0, stopping))
    assert np.abs(tau[0]) == pytest.approx(0.5 * 0.5 + 1.0)  # a heavy joint: the full model
    assert np.abs(tau[6]) < 1.0  # the light wrist at 1e-4 rad/s: no more than stops it


def held_signal(delay: int, period: float = 1e-3, ticks: int = 8) -> np.ndarray:
    """A ramp u = t/period through `delayed` and the hold, logged at each tick."""
    scenario = load_scenario("benchmark", [f"model_error.control_delay={delay}"])
    builder = DiagramBuilder()
    ramp = builder.AddSystem(Integrator(1))
    builder.Connect(builder.AddSystem(ConstantVectorSource([1.0 / period])).get_output_port(),
                    ramp.get_input_port())
    hold = builder.AddSystem(ZeroOrderHold(period, 1))
    builder.Connect(delayed(builder, ramp.get_output_port(), 1, scenario), hold.get_input_port())
    logger = LogVectorOutput(hold.get_output_port(), builder, period)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(ticks * period)
    return logger.FindLog(simulator.get_context()).data()[0]


@pytest.mark.parametrize("delay", [1, 2, 3])
def test_the_control_delay_holds_each_command_that_many_periods_late(delay):
    """The value sampled at t_k is held over [t_k+d, t_k+d+1): the undelayed signal shifted
    by d ticks, zero before (Drake's DiscreteTimeDelay of m steps is m + 1 periods in front
    of the hold; the LCM station applies commands the same way)."""
    direct, late = held_signal(0), held_signal(delay)
    assert np.allclose(direct[2:], np.arange(1, direct.size - 1))  # the ramp, one tick held
    assert np.allclose(late[delay:], direct[:direct.size - delay])
    assert np.all(late[:delay + 1] == 0.0)


def test_without_model_error_the_diagram_has_none_of_its_blocks():
    names = {s.get_name() for s in build_diagram(load_scenario("benchmark"))[0].GetSystems()}
    assert not names & {"joint_friction", "torque_noise", "encoders", "control_delay"}
    every = ["model_error.friction=true", "model_error.torque_noise=0.1",
             "model_error.encoder_resolution=1.0e-4", "model_error.control_delay=2"]
    names = {s.get_name() for s in build_diagram(load_scenario("benchmark", every))[0]
             .GetSystems()}
    assert {"joint_friction", "torque_noise", "encoders", "control_delay"} <= names


@pytest.mark.parametrize("overrides, message", [
    (["model_error.payload_mass=-1"], "model_error.payload_mass: must be >= 0"),
    (["model_error.mass_scale=3"], "model_error.mass_scale: must be within"),
    (["model_error.control_delay=-1"], "model_error.control_delay: must be within"),
    (["control.gains.ki=1.0e+6"], "control.gains.ki: must be < kp·kv"),
    (["control.disturbance_observer=0.0001"], "control.disturbance_observer: must be 0"),
    (["control.disturbance_observer=0.005", "control.load_observer=0.0001"],
     "control.load_observer: must be 0"),
    (["control.load_point=[0.0, 0.1]"], "control.load_point"),
    (["safety.robot_margin=-0.001"], "safety.robot_margin: must be >= 0"),
    (["safety.robot_margin=0.2"], "safety.activation_distance: must be > safety.clearance"),
    (["safety.speed_target=1.2"], "safety.speed_target: must be in (0, 1]"),
])
def test_the_model_error_section_is_checked(overrides, message):
    with pytest.raises(ScenarioError) as error:
        scenario_from_document({}, "bad", overrides)
    assert message in str(error.value)


def _run_from_q0(scenario):
    """(diagram, handles, root context) of `scenario` simulated from q0 with its plant errors."""
    from pydrake.systems.analysis import Simulator

    from lwa4_drake.simulation.model_error import set_plant_errors

    diagram, handles = build_diagram(scenario)
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    plant_context = handles.plant.GetMyMutableContextFromRoot(root)
    handles.plant.SetPositions(plant_context, handles.q0)
    set_plant_errors(handles.plant, plant_context, handles.model, scenario)
    simulator.AdvanceTo(scenario.duration)
    return diagram, handles, root


def test_the_disturbance_observer_finds_the_payloads_gravity_and_the_torque_cancels_it():
    """At rest under an unknown 0.3 kg payload, τ̂ is the payload's generalized gravity force
    J_payloadᵀ m g, and the tip no longer sags."""
    scenario = load_scenario("benchmark", [*PAYLOAD, "control.disturbance_observer=0.005"])
    diagram, handles, root = _run_from_q0(scenario)
    plant_context = handles.plant.GetMyMutableContextFromRoot(root)
    observer = diagram.GetSubsystemByName("disturbance_observer")
    estimate = observer.GetOutputPort("disturbance").Eval(observer.GetMyContextFromRoot(root))
    plant = arm_plant()
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, handles.plant.GetPositions(plant_context))
    world, tool = plant.world_frame(), plant.GetFrameByName(TOOL_FRAME)
    J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, tool,
                                                np.array([0.0, 0.0, 0.05]), world, world)
    payload_gravity = J.T @ np.array([0.0, 0.0, -9.81 * 0.3])
    assert np.abs(estimate - payload_gravity).max() < 0.02 * np.abs(payload_gravity).max()
    tip_error = handles.controller.log(handles.controller.GetMyContextFromRoot(root))
    assert np.linalg.norm(tip_error["task_error"]) < 5e-4


def test_the_load_observer_finds_the_payloads_mass_and_the_model_holds_its_inertia():
    """At rest under an unknown 0.3 kg payload at the spoon's bowl, the load observer moves
    the payload's gravity out of τ̂ into m̂ = 0.3 kg, and the controller's model (the one the
    filter reads) then holds the payload's inertia: M equals the loaded plant's."""
    scenario = load_scenario("benchmark", [*PAYLOAD, "control.disturbance_observer=0.005",
                                           "control.load_observer=0.2", "safety.enabled=true",
                                           "duration=3.0", "control.runtime=blocks"])
    diagram, handles, root = _run_from_q0(scenario)  # (the blocks: the model port)
    plant_context = handles.plant.GetMyMutableContextFromRoot(root)
    observer = diagram.GetSubsystemByName("disturbance_observer")
    observer_context = observer.GetMyContextFromRoot(root)
    assert observer.load_mass(observer_context) == pytest.approx(0.3, rel=0.02)
    offset = observer.GetOutputPort("disturbance").Eval(observer_context)
    gravity = np.abs(handles.plant.CalcGravityGeneralizedForces(plant_context)).max()
    assert np.abs(offset).max() < 0.01 * gravity  # nothing left for the offset to hold
    model = handles.controller.GetOutputPort("model").Eval(
        handles.controller.GetMyContextFromRoot(root))
    n = handles.plant.num_velocities()
    loaded = handles.plant.CalcMassMatrix(plant_context)
    bare = arm_plant().CalcMassMatrix(_at(handles.plant.GetPositions(plant_context)))
    error = np.abs(model[:n * n].reshape(n, n) - loaded).max()
    assert error < 0.05 * np.abs(loaded - bare).max()  # the URDF's M alone is off by all of it


def _at(q: np.ndarray):
    context = arm_plant().CreateDefaultContext()
    arm_plant().SetPositions(context, q)
    return context


def _observe_coulomb(coulomb_time_constant: float, friction: float = 1.0, period: float = 1e-3
                     ) -> tuple[list[tuple[float, float]], float]:
    """The observer on the LWA4 at q0 whose base joint turns at ±0.1 rad/s every 0.1 s, with a
    Coulomb friction the applied torque leaves as the residual: (τ̂ of the base joint, its new
    speed) at each reversal of the last second, and the learned level."""
    plant = arm_plant()
    observer = DisturbanceObserver(plant, period, 0.005, default_joint_limits().effort,
                                   coulomb_time_constant)
    context, model = observer.CreateDefaultContext(), plant.CreateDefaultContext()
    n = plant.num_velocities()
    speeds = [0.1 * np.sign(np.sin(2 * np.pi * 5 * (k + 0.5) * period)) for k in range(2000)]
    after = []
    for k in range(1, len(speeds)):
        qdot, last = np.zeros(n), np.zeros(n)
        qdot[0], last[0] = speeds[k], speeds[k - 1]
        plant.SetPositionsAndVelocities(model, np.concatenate([q0(), qdot]))
        friction_torque = np.zeros(n)
        friction_torque[0] = -friction * np.sign(last[0])  # over the period that just ended
        applied = (plant.CalcMassMatrix(model) @ (qdot - last) / period
                   + plant.CalcBiasTerm(model) - plant.CalcGravityGeneralizedForces(model)
                   - friction_torque)
        observer.state_port.FixValue(context, np.concatenate([q0(), qdot]))
        observer.torque_port.FixValue(context, applied)
        context.SetDiscreteState(observer.EvalUniquePeriodicDiscreteUpdate(context).value())
        if k > 1000 and speeds[k] != speeds[k - 1]:
            after.append((observer.GetOutputPort("disturbance").Eval(context)[0], speeds[k]))
    level = float(observer.coulomb_levels(context)[0])
    return after, level


def test_the_coulomb_level_turns_with_the_joint_at_once():
    """A low-pass estimate of Coulomb friction points the old way for T after each reversal;
    with a Coulomb level it points the new way at once, and the level is the friction's."""
    plain_after, plain_level = _observe_coulomb(0.0)
    assert plain_level == 0.0
    assert all(np.sign(tau) == np.sign(speed) for tau, speed in plain_after)  # still the old way
    after, level = _observe_coulomb(0.005)
    assert level == pytest.approx(1.0, rel=0.05)
    for tau, speed in after:  # −ĉ sign(q̇_new): opposing the new motion
        assert tau == pytest.approx(-np.sign(speed) * 1.0, abs=0.1)


@pytest.mark.parametrize("key", ["coulomb_observer", "load_observer"])
def test_the_observer_s_parts_need_the_disturbance_observer(key):
    with pytest.raises(ScenarioError, match=f"control.{key}: needs control.disturbance"):
        load_scenario("benchmark", [f"control.{key}=0.005"])


def test_torque_noise_is_the_same_in_every_run_of_a_process():
    """Seeded per period, not per instance: a second diagram built in the same process (a
    campaign's worker, the station beside the in-process run) draws the same noise."""
    noisy = load_scenario("benchmark", ["duration=0.2", "model_error.torque_noise=0.5"])
    first, second = simulate(noisy), simulate(noisy)
    assert np.array_equal(first.q, second.q)
    quiet = simulate(load_scenario("benchmark", ["duration=0.2"]))
    assert np.abs(first.q - quiet.q).max() > 1e-6  # the noise moves the arm
