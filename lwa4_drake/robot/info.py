"""`lwa4-sim info`: a robot model as loaded, in numbers (its chain, limits, capsules, tip)."""

from __future__ import annotations

from importlib.metadata import version

import numpy as np
from pydrake.multibody.tree import RevoluteJoint

from lwa4_drake.robot.arm import Robot, robot
from lwa4_drake.robot.description import urdf_of
from lwa4_drake.robot.dh import DH_TABLE, tool_position
from lwa4_drake.robot.limits import joint_limits


def drake_version() -> str:
    return version("drake")


def position_range(lower: float, upper: float) -> str:
    """A joint's position range (rad): "±u" if symmetric, "continuous" if unlimited."""
    if np.isinf(lower) and np.isinf(upper):
        return "continuous"
    return f"±{upper:.3f}" if lower == -upper else f"[{lower:.3f}, {upper:.3f}]"


def moving_mass(arm: Robot) -> float:
    """The mass (kg) of the arm's bodies that a joint moves (all but the base's)."""
    plant = arm.plant
    base = plant.GetFrameByName(arm.description.base_frame).body()
    return sum(plant.get_body(index).default_mass()
               for index in plant.GetBodyIndices(plant.GetModelInstanceByName(
                   plant.GetModelInstanceName(base.model_instance())))
               if index != base.index())


def robot_info(name_or_path: str = "lwa4") -> str:
    """The robot's model: per joint its origin, axis, child's mass and limits; its capsules,
    tool and tip at q0 (the LWA4 also with the paper's DH table and its tip)."""
    arm = robot(name_or_path)
    plant = arm.plant
    limits = joint_limits(plant)
    joints = [plant.get_joint(index) for index in plant.GetJointIndices()
              if isinstance(plant.get_joint(index), RevoluteJoint)]
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, arm.q0)
    tip = plant.CalcPointsPositions(context, plant.GetFrameByName(arm.tool_frame),
                                    np.zeros(3), plant.world_frame()).ravel().round(6) + 0.0
    lines = [f"{arm.name} model: {urdf_of(arm.path, arm.description)}",
             f"drake {drake_version()}", ""]
    if arm.name == "lwa4":
        lines.append("DH table (paper Table 1, standard DH, theta_i = q_i):")
        lines.append("  i   d_i (m)    a_i (m)  alpha_i (rad)")
        lines += [f"  {i}  {d:9.6f}  {a:9.6f}  {alpha:+13.6f}"
                  for i, (d, a, alpha) in enumerate(DH_TABLE, 1)]
        lines.append("")
    lines.append("chain (joint origin in its parent, axis in its frame; the child's mass):")
    lines.append("  i  joint                 origin (m)                 axis      mass (kg)"
                 "  limit (rad)  vel (rad/s)  effort (N m)")
    for i, joint in enumerate(joints):
        origin = joint.frame_on_parent().GetFixedPoseInBodyFrame().translation().round(6) + 0.0
        axis = np.round(joint.revolute_axis(), 3) + 0.0
        lines.append(
            f"  {i + 1}  {joint.name():20s}  [{origin[0]:8.5f}, {origin[1]:8.5f}, "
            f"{origin[2]:8.5f}]  [{axis[0]:2.0f},{axis[1]:2.0f},{axis[2]:2.0f}]  "
            f"{joint.child_body().default_mass():9.3f}  "
            f"{position_range(limits.position_lower[i], limits.position_upper[i]):>11s}  "
            f"{limits.velocity[i]:11.3f}  {limits.effort[i]:12.1f}")
    tool = arm.description.tool
    lines += [
        f"total moving mass: {moving_mass(arm):.3f} kg",
        f"joints: {', '.join(arm.joint_names)}; actuators: {plant.num_actuators()}",
        "avoidance links (capsules along the body's z, z0 -> z1):",
        *(f"  {link.name} on {link.body}: r = {link.radius:.3f} m, z {link.start[2]:+.5f} -> "
          f"{link.end[2]:+.5f} m, moved by joints 1..{arm.joint_counts[link.name]}"
          for link in arm.links),
        f"tool link: {arm.tool_link}",
        f"tool point ({tool.frame}): {np.round(tool.point, 6).tolist()} m in {tool.body}",
        f"q0 = {arm.description.q0_deg} deg",
        f"tip at q0 (Drake): [{tip[0]:.4f}, {tip[1]:.4f}, {tip[2]:.4f}] m",
    ]
    if arm.name == "lwa4":
        lines.append(f"tip at q0 (DH reference): "
                     f"{(np.round(tool_position(arm.q0), 4) + 0.0).tolist()} m")
    return "\n".join(lines)
