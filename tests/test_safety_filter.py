"""The safety filter: its QP against Drake's solvers, ḣ and ḧ against finite differences,
and the clearance it keeps where the paper's method alone collides."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pydrake.solvers import ClarabelSolver, MathematicalProgram

from lwa4_drake.control.safety.qp import INFEASIBLE, OPTIMAL, solve_qp
from lwa4_drake.results.metrics import compute_metrics
from lwa4_drake.robot.lwa4 import default_joint_limits, q0
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.simulation.simulate import simulate
from tests.conftest import make_filter_rig, make_objective_rig

CLEARANCE_M = 0.01
MARGIN_M = 1e-3  # the acceptance: no link closer than d_s − 1 mm


def test_qp_matches_drake_on_random_problems():
    rng = np.random.default_rng(3)
    feasible = infeasible = 0
    for _ in range(120):
        n, rows = int(rng.integers(2, 8)), int(rng.integers(1, 20))
        A = rng.normal(size=(n, n))
        H, C, d = A @ A.T + 0.1 * np.eye(n), rng.normal(size=(rows, n)), rng.normal(size=rows)
        y, status, _ = solve_qp(H, C, d)
        prog = MathematicalProgram()
        x = prog.NewContinuousVariables(n)
        prog.AddQuadraticCost(H, np.zeros(n), x)
        prog.AddLinearConstraint(C, d, np.full(rows, np.inf), x)
        result = ClarabelSolver().Solve(prog)
        if result.is_success():
            feasible += 1
            assert status == OPTIMAL
            np.testing.assert_allclose(y, result.GetSolution(x), atol=1e-6)
            assert (C @ y - d).min() > -1e-9
        else:
            infeasible += 1
            assert status == INFEASIBLE
    assert feasible > 20 and infeasible > 20


def test_inactive_constraints_give_exactly_zero():
    y, status, active = solve_qp(np.eye(3), np.eye(3), -np.ones(3))
    assert status == OPTIMAL and active == 0 and not y.any()


def test_barrier_rates_match_finite_differences_of_the_distance():
    """ḣ = (J_cᵀn̂)·q̇ and ḧ = (J_cᵀn̂)·q̈ + d/dt(J_cᵀn̂)·q̇ along q(t) = q0 + v t + ½ a t²."""
    rig = make_objective_rig(obstacles=(("a", (0.12, 0.05, 0.5), 0.0),
                                        ("b", (0.3, -0.2, 0.7), 0.03)))
    rng = np.random.default_rng(5)
    p, n, h = rig.arm.table.num_pairs, 7, 1e-4
    for _ in range(10):
        q, v, a = q0() + rng.uniform(-0.4, 0.4, n), rng.normal(size=n), rng.normal(size=n)

        def clearance(t):
            root, _, _ = rig.arm.contexts(q + v * t + 0.5 * a * t * t, v + a * t)
            return rig.block.GetOutputPort("clearance").Eval(rig.block.GetMyContextFromRoot(root))

        c = clearance(0.0)
        d, d_rate = c[:p], c[p:2 * p]
        JTu, drift = c[2 * p:2 * p + p * n].reshape(p, n), c[3 * p + p * n:4 * p + p * n]
        d_plus, d_minus = clearance(h)[:p], clearance(-h)[:p]
        np.testing.assert_allclose(d_rate, (d_plus - d_minus) / (2 * h), atol=1e-6)
        np.testing.assert_allclose(JTu @ a + drift, (d_plus - 2 * d + d_minus) / h**2, atol=2e-3)


def run(name: str, *overrides: str):
    scenario = load_scenario(name, list(overrides))
    series = simulate(scenario)
    return series, compute_metrics(series, scenario, default_joint_limits())


@pytest.mark.parametrize("model", ["capsule", "line"])
def test_the_escape_sweep_keeps_the_clearance_with_the_filter(model):
    for vm in (0.1, 0.5, 1.0, 2.0, 5.0, 7.0, 10.0, 12.0, 15.0, 20.0):
        series, metrics = run("escape_sweep", f"avoidance.escape_velocity={vm}",
                              f"avoidance.distance_model={model}", "safety.enabled=true")
        assert series.status == "ok"
        assert series.capsule_distances.min() > CLEARANCE_M - MARGIN_M, (model, vm)
        assert metrics["safety_infeasible_steps"] == 0


def test_in_plane_drawback_the_task_yields_and_the_link_keeps_clear():
    unfiltered, _ = run("drawback_perpendicular")
    assert unfiltered.capsule_distances.min() < 0  # the paper's method runs into it
    series, metrics = run("drawback_perpendicular", "safety.enabled=true")
    assert series.capsule_distances.min() > CLEARANCE_M - MARGIN_M
    assert metrics["safety_task_yield_s"] > 0  # joint 1 cannot help: the task must give way
    assert metrics["max_task_deviation_from_nominal_m"] > 1e-3


def test_where_the_filter_never_acts_the_run_is_bit_identical():
    plain, _ = run("benchmark", "duration=2.0")
    filtered, metrics = run("benchmark", "duration=2.0", "safety.enabled=true")
    assert metrics["safety_active_s"] == 0.0
    assert np.array_equal(plain.q, filtered.q) and np.array_equal(plain.torque, filtered.torque)


def test_self_motion_keeps_the_clearance_without_costing_the_task():
    """Strict law, full N: where the null space suffices the task error stays put."""
    common = ("avoidance.escape_velocity=12", "control.null_space=strict",
              "control.nonlinear_terms=full")
    plain, _ = run("escape_sweep", *common)
    filtered, metrics = run("escape_sweep", *common, "safety.enabled=true")
    assert metrics["safety_active_s"] > 0 and metrics["safety_task_yield_s"] == 0
    assert filtered.capsule_distances.min() > CLEARANCE_M - MARGIN_M
    error = [np.linalg.norm(s.task_error, axis=1) for s in (plain, filtered)]
    assert np.abs(error[1] - error[0]).max() < 5e-5


def test_qp_at_a_degenerate_vertex_keeps_at_most_n_constraints_active():
    """Five constraints through the optimum (1, 1) of a 2-variable problem."""
    C = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [2.0, 1.0], [1.0, 2.0]])
    d = np.array([1.0, 1.0, 2.0, 3.0, 3.0])
    for order in ([0, 1, 2, 3, 4], [2, 3, 4, 0, 1], [4, 3, 2, 1, 0]):
        y, status, active = solve_qp(np.diag([1.0, 3.0]), C[order] * 1.000001, d[order])
        assert status == OPTIMAL and active <= 2
        np.testing.assert_allclose(y, [1.0, 1.0], atol=1e-5)


@pytest.mark.parametrize("index", range(12))
def test_random_campaign_scenes_keep_the_clearance_with_the_filter(index):
    """Seeded campaign scenes (obstacles placed on the method-free run's links): with the
    filter, every link stays outside d_s − 1 mm (the 200-scene campaign checks 1000 runs)."""
    from lwa4_drake.simulation.scenario import scenario_from_document
    from lwa4_drake.studies.campaign.methods import METHODS
    from lwa4_drake.studies.campaign.scenes import scene_document

    scenario = scenario_from_document(scene_document(11, index), "scene",
                                      list(METHODS["exp_vm20+safety"]))
    assert scenario.safety.enabled
    series = simulate(scenario)
    assert series.status == "ok", series.message
    assert series.capsule_distances.min() > CLEARANCE_M - MARGIN_M


def test_qp_reports_a_pinch_infeasible_instead_of_a_drifted_answer():
    """Stage 1 of a campaign scene (two spheres pinching link three): nearly dependent rows.
    Clarabel finds it infeasible; the solver must not call a violated answer optimal."""
    case = np.load(Path(__file__).parent / "data" / "pinch_qp.npz")
    H, C, d = case["H"], case["C"], case["d"]
    y, status, _ = solve_qp(H, C, d)
    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(H.shape[0])
    prog.AddQuadraticCost(H, np.zeros(H.shape[0]), x)
    prog.AddLinearConstraint(C, d, np.full(d.size, np.inf), x)
    assert not ClarabelSolver().Solve(prog).is_success()
    assert status == INFEASIBLE



#: safety_filter's arguments (the stored tick's arrays).
FILTER_ARGUMENTS = ("state", "model", "qddot_nom", "tau_nom", "clearance_terms", "clearances",
                    "gravity_only", "active", "task_rows", "gains", "task_may_yield", "effort",
                    "speed_limits", "use_speed_limits", "hard_limits", "position_lower",
                    "position_upper", "path", "pfl", "margins", "pair_radii")


def test_a_stiff_least_violation_is_solved_and_keeps_the_joint_speeds():
    """A tick of an adversarial scene seen through the camera: a hand at the arm, joint 2
    at its speed target, the contact speed rows at odds with the joint speed rows. Stage 4
    softens them at weights of up to 1e8, a problem Clarabel solves; the filter must too,
    and keep every joint's speed row, not fall to stage 6 (the limits softened), which sent
    joint 4 (81.5 N·m) to 1.03× its URDF speed."""
    from lwa4_drake.control.safety.kernels import LEAST_VIOLATION, safety_filter

    case = np.load(Path(__file__).parent / "data" / "stiff_least_violation.npz")
    args = {k: case[k].item() if case[k].ndim == 0 else case[k] for k in FILTER_ARGUMENTS}
    exact = np.zeros(case["tau_nom"].size)  # (recorded before the filter measured an error)
    tau, qddot, stage, *_ = safety_filter(**args, acceleration_error=exact)
    assert stage == LEAST_VIOLATION
    n = tau.size
    qdot, gains = case["state"][n:], case["gains"]
    target, gain = gains[10] * case["speed_limits"], gains[4]
    assert np.all(np.abs(tau) <= case["effort"] * (1 + 1e-9))
    assert np.all(qddot <= gain * (target - qdot) + 1e-6)  # |q̇| <= target as the barrier
    assert np.all(qddot >= -gain * (target + qdot) - 1e-6)


def test_a_closing_speed_no_effort_can_answer_gets_the_least_violation_within_the_limits():
    """Stage 4: a part closing at 30 m/s inside the clearance asks for more than the
    efforts give; the filter then violates the row as little as it can, within the efforts,
    instead of passing τ_nom on (which asked nothing of the row)."""
    from lwa4_drake.control.safety.kernels import LEAST_VIOLATION
    from lwa4_drake.robot.lwa4 import joint_limits

    rig = make_filter_rig(load_scenario("benchmark", ["safety.enabled=true"]))
    block, context, plant, q, M = rig.block, rig.context, rig.plant, rig.q, rig.M
    n = plant.num_velocities()
    scratch = plant.CreateDefaultContext()
    plant.SetPositions(scratch, q)
    row = np.zeros(n)
    row[1] = 0.4  # joint 2 moves the link away at 0.4 m per rad
    # d, ḋ, J_cᵀn̂, the drifts and the three exposed speeds (control/objective/kernels.py)
    block.clearance_port.FixValue(context, np.concatenate(([0.009], [-30.0], row, np.zeros(5))))
    tau_nom = -plant.CalcGravityGeneralizedForces(scratch)
    block.torque_port.FixValue(context, tau_nom)
    block.acceleration_port.FixValue(context, np.zeros(n))
    block.state_port.FixValue(context, np.concatenate([q, np.zeros(n)]))
    tau = block.GetOutputPort("torque").Eval(context)
    assert block.GetOutputPort("safety_log").Eval(context)[0] == LEAST_VIOLATION
    effort = joint_limits(plant).effort
    assert np.all(np.abs(tau) <= effort * (1 + 1e-9))
    qddot = np.linalg.solve(M, tau - tau_nom)
    # the row asks ḧ >= k1·30 + k0·0.001 = 3002.5 m/s², far beyond the efforts: the filter
    # pushes as hard as they allow (passing τ_nom on would give the row nothing)
    assert row @ qddot > 20.0


def test_the_robot_margin_moves_the_clearance_the_filter_holds():
    """Driven into a point obstacle the task cannot avoid, the filter holds the link at d_s;
    with Z_r = 5 mm (safety.robot_margin) at d_s + Z_r, as exactly."""
    for margin in (0.0, 0.005):
        series, _ = run("drawback_perpendicular", "safety.enabled=true",
                        f"safety.robot_margin={margin}")
        assert series.capsule_distances.min() == pytest.approx(CLEARANCE_M + margin, abs=5e-5)
