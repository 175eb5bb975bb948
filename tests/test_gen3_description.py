"""The Kinova Gen3 7-DoF's description: urdf/kinova_gen3.urdf against
Kinova's published numbers (SPEC §13) and against physics, and the robot files of both arms
(robot/description.py) against their URDFs and, for the LWA4, against robot/lwa4.py."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, RevoluteJoint

from lwa4_drake.robot.description import (
    add_described_robot,
    check_description,
    load_robot_description,
    shipped_robot_file,
    urdf_capsules,
    urdf_of,
)
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.robot.lwa4 import (
    BASE_FRAME,
    BODY_NAMES,
    PAPER_LINK_BODY,
    Q0_DEG,
    TOOL_FRAME,
    TOOL_LINK,
    add_lwa4,
    tool_point_in_last_body,
)

GEN3 = shipped_robot_file("kinova_gen3")
LWA4 = shipped_robot_file("lwa4")
JOINTS = [f"joint_{k}" for k in range(1, 8)]
#: Kinova's figures (SPEC §13; the URDF's header cites the files).
POSITION_LIMIT = [np.inf, 2.41, np.inf, 2.66, np.inf, 2.23, np.inf]
SPEED = [1.3963] * 4 + [1.2218] * 3
EFFORT = [39.0] * 4 + [9.0] * 3
MASSES = {"base_link": 1.697, "shoulder_link": 1.3773, "half_arm_1_link": 1.1636,
          "half_arm_2_link": 1.1636, "forearm_link": 0.9302, "spherical_wrist_1_link": 0.6781,
          "spherical_wrist_2_link": 0.6781, "bracelet_link": 0.5}
#: Each capsule: the frames whose origins its ends stand for, the roll joint's body it
#: lies on (its axis is that joint's), and the bodies whose shells it covers.
CAPSULE_ENDS = {"shoulder": ("base_link", "half_arm_1_link"),
                "upper_arm": ("half_arm_1_link", "forearm_link"),
                "forearm": ("forearm_link", "spherical_wrist_2_link"),
                "wrist": ("spherical_wrist_2_link", "gen3_tool")}
COVERED = {"shoulder": ("base_link", "shoulder_link"),
           "upper_arm": ("half_arm_1_link", "half_arm_2_link"),
           "forearm": ("forearm_link", "spherical_wrist_1_link"),
           "wrist": ("spherical_wrist_2_link", "bracelet_link")}
#: Kinova's offsets of the pitch joints' origins from the roll axes are 6.375 mm at most.
END_TOLERANCE_M = 0.007


@pytest.fixture(scope="module")
def gen3():
    plant = MultibodyPlant(0.0)
    description, model = add_described_robot(plant, GEN3)
    plant.Finalize()
    return plant, model, description


def random_q(rng, plant, count):
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    lower, upper = np.where(np.isfinite(lower), lower, -np.pi), np.where(np.isfinite(upper),
                                                                          upper, np.pi)
    return rng.uniform(lower, upper, size=(count, lower.size))


def segment_distance(point, a, b):
    e = b - a
    s = np.clip((point - a) @ e / (e @ e), 0.0, 1.0)
    return float(np.linalg.norm(point - (a + s * e)))


def world_capsule(plant, context, link):
    X = plant.GetBodyByName(link.body).EvalPoseInWorld(context)
    return X @ np.asarray(link.start, dtype=float), X @ np.asarray(link.end, dtype=float)


def test_the_urdf_is_seven_revolute_joints_about_z_each_actuated(gen3):
    plant, model, _ = gen3
    joints = [plant.get_joint(i) for i in plant.GetJointIndices(model)
              if isinstance(plant.get_joint(i), RevoluteJoint)]
    assert [j.name() for j in joints] == JOINTS
    assert all(np.array_equal(j.revolute_axis(), [0, 0, 1]) for j in joints)
    assert plant.num_positions() == plant.num_actuators() == 7
    assert [plant.get_joint_actuator(i).joint().name()
            for i in plant.GetJointActuatorIndices(model)] == JOINTS


def test_limits_are_kinovas_and_joints_1_3_5_7_are_continuous(gen3):
    plant, _, _ = gen3
    np.testing.assert_array_equal(plant.GetPositionUpperLimits(), POSITION_LIMIT)
    np.testing.assert_array_equal(plant.GetPositionLowerLimits(), -np.array(POSITION_LIMIT))
    np.testing.assert_array_equal(plant.GetVelocityUpperLimits(), SPEED)
    np.testing.assert_array_equal(plant.GetVelocityLowerLimits(), -np.array(SPEED))
    np.testing.assert_array_equal(plant.GetEffortUpperLimits(), EFFORT)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, [10.0, 0, -10.0, 0, 25.0, 0, -25.0])  # several turns: no limit
    assert np.all(np.isfinite(plant.CalcMassMatrix(context)))


def test_masses_are_kinovas_and_the_moving_mass_about_6_5_kg(gen3):
    plant, model, _ = gen3
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(model)]
    masses = {b.name(): b.default_mass() for b in bodies if b.default_mass() > 0}
    assert masses == pytest.approx(MASSES, abs=0)
    moving = sum(m for name, m in masses.items() if name != "base_link")
    assert moving == pytest.approx(6.4909, abs=1e-9)
    assert 6.4 <= moving <= 6.6  # SPEC §13: "≈ 6.5 kg moving"
    for body in bodies:
        assert body.default_spatial_inertia().IsPhysicallyValid(), body.name()


def test_drakes_tip_jacobian_is_the_derivative_of_the_tool_point(gen3, rng):
    plant, model, _ = gen3
    context = plant.CreateDefaultContext()
    tool, world = plant.GetFrameByName("gen3_tool", model), plant.world_frame()

    def tip(q):
        plant.SetPositions(context, q)
        return tool.CalcPoseInWorld(context).translation()

    h = 1e-6
    for q in random_q(rng, plant, 20):
        plant.SetPositions(context, q)
        J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kQDot, tool,
                                                    np.zeros(3), world, world)
        steps = h * np.eye(7)
        numeric = np.column_stack([(tip(q + dq) - tip(q - dq)) / (2 * h) for dq in steps])
        np.testing.assert_allclose(J, numeric, atol=1e-8, rtol=0)


def test_the_compiled_chain_takes_the_gen3_as_it_is(gen3, rng):
    """The package's own kinematics (robot/kinematics.py) read from this plant: Drake's tip and
    J to 1e-10 (the acceptance for J of the Gen3's description, here for the chain's reader)."""
    plant, model, _ = gen3
    tool, world = plant.GetFrameByName("gen3_tool", model), plant.world_frame()
    chain = ChainKinematics(plant, tool)
    context = plant.CreateDefaultContext()
    for q in random_q(rng, plant, 20):
        plant.SetPositions(context, q)
        kinematics = chain(q, np.zeros(7))
        np.testing.assert_allclose(kinematics.tip, tool.CalcPoseInWorld(context).translation(),
                                   atol=1e-10, rtol=0)
        J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kQDot, tool,
                                                    np.zeros(3), world, world)
        np.testing.assert_allclose(kinematics.J, J, atol=1e-10, rtol=0)


def test_straight_up_the_arm_is_its_published_lengths_and_reaches_902_mm(gen3):
    plant, model, _ = gen3
    context = plant.CreateDefaultContext()
    position = {name: plant.GetFrameByName(name, model).CalcPoseInWorld(context).translation()
                for name in ("half_arm_1_link", "gen3_tool")}
    lengths = 0.15643 + 0.12838 + 2 * 0.21038 + 0.20843 + 2 * 0.10593 + 0.061525
    np.testing.assert_allclose(position["gen3_tool"], [0.0, -0.0248501, lengths], atol=1e-9)
    # Kinova's reach: 902 mm from the shoulder (joint 2) to the flange, the arm straight
    assert np.linalg.norm(position["gen3_tool"] - position["half_arm_1_link"]) == \
        pytest.approx(0.902, abs=0.001)


def test_capsules_run_from_joint_origin_to_joint_origin_on_the_roll_axes(gen3, rng):
    """Each capsule's ends stand within Kinova's offsets of the joint origins that bound its
    links, its roll joint's origin lies on it, and consecutive capsules meet."""
    plant, model, description = gen3
    context = plant.CreateDefaultContext()
    assert [link.name for link in description.links] == list(CAPSULE_ENDS)

    def origin(name):
        return plant.GetFrameByName(name, model).CalcPoseInWorld(context).translation()

    for q in random_q(rng, plant, 10):
        plant.SetPositions(context, q)
        ends = []
        for link in description.links:
            a, b = world_capsule(plant, context, link)
            first, last = CAPSULE_ENDS[link.name]
            assert np.linalg.norm(a - origin(first)) < END_TOLERANCE_M, link.name
            assert np.linalg.norm(b - origin(last)) < END_TOLERANCE_M, link.name
            assert segment_distance(origin(link.body), a, b) < 1e-9, link.name
            ends.append((a, b))
        for (_, b), (a, _) in pairwise(ends):
            assert np.linalg.norm(b - a) < 2 * END_TOLERANCE_M
        np.testing.assert_allclose(ends[-1][1], origin("gen3_tool"), atol=1e-12)


def test_capsules_hold_the_mass_of_the_links_they_cover(gen3, rng):
    """All of a body's mass lies inside its shell: each covered body's centre of mass inside
    the capsule, and its radius of gyration about the capsule's axis below the radius."""
    plant, model, description = gen3
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, random_q(rng, plant, 1)[0])
    for link in description.links:
        a, b = world_capsule(plant, context, link)
        u = (b - a) / np.linalg.norm(b - a)
        for name in COVERED[link.name]:
            body = plant.GetBodyByName(name, model)
            X = body.EvalPoseInWorld(context)
            assert segment_distance(X @ body.default_com(), a, b) < link.radius, name
            M = body.default_spatial_inertia().ReExpress(X.rotation()).Shift(a - X.translation())
            I = M.CalcRotationalInertia().CopyToFullMatrix3()
            assert np.sqrt(u @ I @ u / M.get_mass()) < link.radius, name


def test_the_gen3_starts_elbow_up_with_the_tool_in_front_of_the_base(gen3):
    plant, model, description = gen3
    assert check_description(description, plant, model) == []
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, np.radians(description.q0_deg))

    def pose(name):
        return plant.GetFrameByName(name, model).CalcPoseInWorld(context)

    tool = pose("gen3_tool")
    shoulder, elbow, wrist = (pose(name).translation()[2] for name in (
        "half_arm_1_link", "forearm_link", "spherical_wrist_2_link"))
    assert elbow > shoulder + 0.3 and elbow > wrist + 0.2  # elbow up
    np.testing.assert_allclose(tool.translation(), [0.4567, 0.0014, 0.4337], atol=1e-4)
    np.testing.assert_allclose(tool.rotation().col(2), [1.0, 0.0, 0.0], atol=1e-6)


@pytest.mark.parametrize("path", [LWA4, GEN3], ids=["lwa4", "kinova_gen3"])
def test_a_robot_file_restates_its_urdfs_capsules_and_tool(path):
    description = load_robot_description(path)
    capsules = urdf_capsules(urdf_of(path, description))
    assert sorted(capsules) == sorted(link.name for link in description.links)
    plant = MultibodyPlant(0.0)
    _, model = add_described_robot(plant, path)
    plant.Finalize()
    assert check_description(description, plant, model) == []
    for link in description.links:
        capsule = capsules[link.name]
        assert (capsule.body, capsule.radius) == (link.body, link.radius)
        ends = sorted([capsule.start.tolist(), capsule.end.tolist()])
        np.testing.assert_allclose(ends, sorted([link.start, link.end]), atol=1e-12)
    tool = plant.GetFrameByName(description.tool.frame, model)
    X = tool.CalcPose(plant.CreateDefaultContext(), plant.GetFrameByName(description.tool.body))
    np.testing.assert_allclose(X.translation(), description.tool.point, atol=1e-12)


def test_the_lwa4_file_holds_todays_values():
    description = load_robot_description(LWA4)
    assert (description.base_frame, description.tool.frame) == (BASE_FRAME, TOOL_FRAME)
    assert description.q0_deg == list(Q0_DEG)
    assert [(link.name, link.body) for link in description.links] == [
        (f"link{k}", BODY_NAMES[body - 1]) for k, body in PAPER_LINK_BODY.items()]
    assert description.tool_link == f"link{TOOL_LINK}"
    plant = MultibodyPlant(0.0)
    model = add_lwa4(plant)
    plant.Finalize()
    assert description.tool.body == BODY_NAMES[-1]
    np.testing.assert_allclose(description.tool.point, tool_point_in_last_body(plant, model),
                               atol=1e-15, rtol=0)
    for link in description.links:  # LinkCapsule's convention: z = 0 .. length
        assert link.start == [0.0, 0.0, 0.0] and link.end[:2] == [0.0, 0.0]


def test_a_robot_file_missing_a_key_is_refused(tmp_path):
    text = GEN3.read_text().replace("tool_link: wrist\n", "")
    path = tmp_path / "broken.robot.yaml"
    path.write_text(text)
    with pytest.raises(Exception, match="tool_link"):
        load_robot_description(path)
