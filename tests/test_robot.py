"""The LWA4 model: Drake's kinematics against the DH reference, dynamics, limits, distances."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from lwa4_drake.robot.dh import DH_TABLE, TOOL_OFFSET_M, dh_frames, tool_position
from lwa4_drake.robot.lwa4 import BODY_NAMES, JOINT_NAMES, PAPER_LINK_BODY, q0
from tests.conftest import random_configuration


def drake_dh_frame(arm, plant_context, k: int) -> np.ndarray:
    """DH frame k from Drake: arm_k_link * Tz(d_k) Rx(alpha_k) (the URDF's convention)."""
    d, _, alpha = DH_TABLE[k - 1]
    body = arm.plant.GetBodyByName(BODY_NAMES[k - 1], arm.model)
    X_WB = arm.plant.EvalBodyPoseInWorld(plant_context, body)
    return (X_WB @ RigidTransform(RotationMatrix.MakeXRotation(alpha), [0, 0, d])).GetAsMatrix4()


def test_forward_kinematics_matches_dh_reference(arm, rng):
    for _ in range(100):
        q = random_configuration(rng, arm)
        _, plant_context, _ = arm.contexts(q)
        reference = dh_frames(q)
        for k in range(1, 8):
            np.testing.assert_allclose(drake_dh_frame(arm, plant_context, k), reference[k],
                                       atol=1e-9, rtol=0)
        tip = arm.plant.CalcPointsPositions(
            plant_context, arm.plant.GetFrameByName("lwa4_tool", arm.model), np.zeros(3),
            arm.plant.world_frame(),
        ).ravel()
        np.testing.assert_allclose(tip, tool_position(q), atol=1e-9, rtol=0)


def test_tip_at_initial_configuration():
    np.testing.assert_allclose(tool_position(q0()), [0.4908, 0.0, 0.7841], atol=1e-4)
    assert TOOL_OFFSET_M == pytest.approx(0.0824)


def test_signed_distances_of_link_two_at_q0(arm):
    _, query = arm.query(q0())
    link_two = arm.table.links[list(PAPER_LINK_BODY).index(2)].geometry_id
    distances = {}
    for pair in query.ComputeSignedDistancePairwiseClosestPoints(np.inf):
        ids = {pair.id_A, pair.id_B}
        if link_two in ids:
            (other,) = ids - {link_two}
            name = arm.scene_graph.model_inspector().GetName(other)
            distances[name] = pair.distance
    assert distances["obstacle_ob1"] * 1e3 == pytest.approx(71.83, abs=0.05)
    assert distances["obstacle_ob2"] * 1e3 == pytest.approx(78.43, abs=0.05)


def test_only_robot_obstacle_pairs_are_queried(arm):
    _, query = arm.query(q0())
    pairs = query.ComputeSignedDistancePairwiseClosestPoints(np.inf)
    assert len(pairs) == 4 * 2  # 4 link capsules x 2 obstacles, no robot-robot pair


def test_mass_matrix_is_symmetric_positive_definite(arm, rng):
    for _ in range(20):
        _, plant_context, _ = arm.contexts(random_configuration(rng, arm))
        M = arm.plant.CalcMassMatrix(plant_context)
        np.testing.assert_allclose(M, M.T, atol=1e-12)
        assert np.linalg.eigvalsh(M).min() > 1e-6


def test_actuation_and_limits_load_as_written(arm):
    plant = arm.plant
    assert plant.num_actuators() == 7
    assert plant.get_actuation_input_port(arm.model).size() == 7
    np.testing.assert_array_equal(
        plant.GetPositionUpperLimits(), [3.12, 2.12, 3.12, 2.16, 3.12, 2.07, 2.94])
    np.testing.assert_array_equal(plant.GetPositionLowerLimits(), -plant.GetPositionUpperLimits())
    np.testing.assert_array_equal(
        plant.GetVelocityUpperLimits(), [0.436, 0.436, 0.419, 0.419, 0.436, 1.257, 1.257])
    np.testing.assert_array_equal(plant.GetEffortUpperLimits(), [216, 216, 81.5, 81.5, 20.7, 15, 15])
    masses = [plant.GetBodyByName(b, arm.model).default_mass() for b in BODY_NAMES]
    np.testing.assert_allclose(masses, [3.6, 2.0, 2.0, 1.2, 1.2, 1.9, 0.05])
    assert [plant.GetJointByName(j, arm.model).name() for j in JOINT_NAMES] == list(JOINT_NAMES)


def test_info_command_prints_the_model(tmp_path):
    result = subprocess.run([sys.executable, "-m", "lwa4_drake.cli", "info"], cwd=tmp_path,
                            capture_output=True, text=True, check=True)
    assert "tip at q0 (Drake): [0.4908, 0.0000, 0.7841] m" in result.stdout
    assert "total moving mass: 11.950 kg" in result.stdout


def test_info_prints_another_robot_and_refuses_an_unknown_one(tmp_path):
    def info(*args):
        return subprocess.run([sys.executable, "-m", "lwa4_drake.cli", "info", *args],
                              cwd=tmp_path, capture_output=True, text=True)

    gen3 = info("--robot", "kinova_gen3")
    assert gen3.returncode == 0 and "total moving mass: 6.491 kg" in gen3.stdout
    assert gen3.stdout.count("continuous") == 4 and "±2.410" in gen3.stdout
    assert "upper_arm on half_arm_2_link: r = 0.055 m" in gen3.stdout
    assert "DH table" not in gen3.stdout
    assert info("gen3_benchmark").stdout == gen3.stdout
    unknown = info("--robot", "nope")
    assert unknown.returncode == 2 and unknown.stderr.count("\n") == 1
