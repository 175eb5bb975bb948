"""The task-space controller (11)-(13): the law itself and the closed loop."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from lwa4_drake.control.law.kernels import task_space_law
from lwa4_drake.control.law.system import ControllerSettings
from lwa4_drake.simulation.diagram import build_diagram
from lwa4_drake.simulation.scenario import scenario_from_document
from lwa4_drake.simulation.simulate import simulate
from tests.conftest import random_configuration

NEAR_LINK_TWO = {"name": "near", "position": [0.12, 0.05, 0.5], "radius": 0.0}


def scenario(**overrides):
    document = {
        "name": "test",
        "duration": 1.0,
        "obstacles": [NEAR_LINK_TWO],
        "trajectory": {"displacement": [-0.15, 0.05, -0.05], "peak_speed": 0.2,
                       "acceleration": 1.0},
        "control": {"nonlinear_terms": "full", "null_space": "strict",
                    "gains": {"kp": 100.0, "kv": 20.0, "kn": 50.0}},
        "avoidance": {"escape_velocity": 2.0},
    }
    for key, value in overrides.items():
        section, _, name = key.partition("__")
        if name:
            document.setdefault(section, {})[name] = value
        else:
            document[section] = value
    return scenario_from_document(document, "test")


def test_paper_and_strict_differ_exactly_by_the_drift_term(arm, rng):
    active, held, rows = ControllerSettings().selection
    for _ in range(20):
        q, qdot = random_configuration(rng, arm), rng.normal(size=7)
        k = arm.chain(q, qdot)
        g, g_dot, x = rng.normal(size=7), rng.normal(size=7), rng.normal(size=(3, 3))
        paper, strict = (task_space_law(
            q, qdot, np.eye(7), np.zeros(7), k.tip, k.J, k.J_dot, *x, g, g_dot, q, 200.0, 200.0,
            170.0, law_is_strict, 0.02, 0.02, active, held, rows) for law_is_strict in (False, True))
        Jp = np.linalg.pinv(k.J)
        P = np.eye(7) - Jp @ k.J
        np.testing.assert_allclose(paper[6], P, atol=1e-9)  # the projector the law used
        np.testing.assert_allclose(strict[1] - paper[1], Jp @ k.J_dot @ P @ g, atol=1e-10)


def task_residual(handles, root):
    """ë + K_v ė + K_p e at the current state, from forward dynamics of the actual torque."""
    plant, controller = handles.plant, handles.controller
    plant_context = plant.GetMyContextFromRoot(root)
    controller_context = controller.GetMyContextFromRoot(root)
    torque = controller.tick(controller_context).torque
    log = controller.log(controller_context)
    M = plant.CalcMassMatrix(plant_context)
    forces = plant.CalcGravityGeneralizedForces(plant_context) - plant.CalcBiasTerm(plant_context)
    qddot = np.linalg.solve(M, torque + forces)
    q, qdot = plant.GetPositions(plant_context), plant.GetVelocities(plant_context)
    kinematics = handles.chain(q, qdot)
    J, J_dot = kinematics.J, kinematics.J_dot
    traj_context = handles.trajectory.GetMyContextFromRoot(root)
    motion = handles.trajectory.get_output_port().Eval(traj_context)
    xdot_d, xddot_d = motion[3:6], motion[6:]
    s = controller.settings
    e_ddot = xddot_d - (J @ qddot + J_dot @ qdot)
    e_dot = xdot_d - J @ qdot
    return e_ddot + s.kv * e_dot + s.kp * log["task_error"], log


@pytest.mark.parametrize("law", ["strict", "paper"])
def test_error_dynamics_along_a_run(law):
    """Strict + full N: ë + K_v ė + K_p e = 0 at every sampled state; paper: = J̇Pg ≠ 0."""
    diagram, handles = build_diagram(scenario(control__null_space=law))
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    handles.plant.SetPositions(handles.plant.GetMyContextFromRoot(root), handles.q0)
    handles.objective.set_gain(handles.objective.GetMyContextFromRoot(root), 2.0)
    residuals, null_motion = [], []
    for t in np.arange(0.05, 1.0, 0.05):
        simulator.AdvanceTo(t)
        residual, terms = task_residual(handles, root)
        residuals.append(np.linalg.norm(residual))
        null_motion.append(np.linalg.norm(terms["null_space_error"]))
    assert max(null_motion) > 1e-3  # the null-space term is active
    if law == "strict":
        assert max(residuals) < 1e-8
    else:
        assert max(residuals) > 1e-4


def test_task_error_decays_at_the_rate_the_gains_imply():
    """From an initial offset, e(t) follows ë + K_v ė + K_p e = 0 (critically damped, ω = 10)."""
    sc = scenario(trajectory__displacement=[0.0, 0.0, 0.0], duration=1.5)
    diagram, handles = build_diagram(sc)
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    offset = np.radians([3.0, -2.0, 2.0, 3.0, -2.0, 2.0, 1.0])
    handles.plant.SetPositions(handles.plant.GetMyContextFromRoot(root), handles.q0 + offset)
    handles.objective.set_gain(handles.objective.GetMyContextFromRoot(root), 2.0)
    controller_context = handles.controller.GetMyContextFromRoot(root)
    e0 = handles.controller.log(controller_context)["task_error"].copy()
    assert np.linalg.norm(e0) > 0.01
    for t in (0.1, 0.2, 0.4, 0.8, 1.2):
        simulator.AdvanceTo(t)
        e = handles.controller.log(controller_context)["task_error"]
        expected = e0 * (1 + 10 * t) * np.exp(-10 * t)
        np.testing.assert_allclose(e, expected, atol=2e-3 * np.linalg.norm(e0))


def test_strict_hold_keeps_the_tip_while_link_two_escapes():
    sc = scenario(trajectory__displacement=[0.0, 0.0, 0.0], duration=5.0,
                  avoidance={"escape_velocity": 2.0, "links": [2]})
    series = simulate(sc)
    assert series.status == "ok"
    drift = np.linalg.norm(series.tip_position - series.tip_position[0], axis=1)
    assert drift.max() < 1e-5
    distance = series.distances[:, 0]
    assert distance[-1] > distance[0] + 0.01
