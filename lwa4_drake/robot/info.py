"""`lwa4-sim info`: the robot model as loaded, in numbers."""

from __future__ import annotations

from importlib.metadata import version

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from lwa4_drake.robot.dh import DH_TABLE, tool_position
from lwa4_drake.robot.lwa4 import (
    BODY_NAMES,
    JOINT_NAMES,
    PAPER_LINK_BODY,
    Q0_DEG,
    add_lwa4,
    joint_limits,
    q0,
    tool_point_in_last_body,
    urdf_path,
)


def drake_version() -> str:
    return version("drake")


def robot_info() -> str:
    plant = MultibodyPlant(0.0)
    model = add_lwa4(plant)
    plant.Finalize()
    limits = joint_limits(plant)
    masses = [plant.GetBodyByName(name, model).default_mass() for name in BODY_NAMES]
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0())
    tip = plant.CalcPointsPositions(
        context, plant.GetFrameByName(BODY_NAMES[-1], model),
        tool_point_in_last_body(plant, model), plant.world_frame(),
    ).ravel().round(6) + 0.0  # + 0.0 turns -0.0 into 0.0
    lines = [
        f"LWA4 model: {urdf_path()}",
        f"drake {drake_version()}",
        "",
        "DH table (paper Table 1, standard DH, theta_i = q_i):",
        "  i   d_i (m)    a_i (m)  alpha_i (rad)  mass (kg)  limit (rad)  vel (rad/s)  effort (N m)",
    ]
    for i, ((d, a, alpha), m) in enumerate(zip(DH_TABLE, masses, strict=True)):
        lines.append(
            f"  {i + 1}  {d:9.6f}  {a:9.6f}  {alpha:+13.6f}  {m:9.3f}  "
            f"±{limits.position_upper[i]:10.3f}  {limits.velocity[i]:11.3f}  {limits.effort[i]:12.1f}"
        )
    lines += [
        f"total moving mass: {sum(masses):.3f} kg",
        f"joints: {', '.join(JOINT_NAMES)}; actuators: {plant.num_actuators()}",
        "paper links (collision capsules, r = 0.04 m): "
        + ", ".join(f"{link} on {BODY_NAMES[k - 1]}" for link, k in PAPER_LINK_BODY.items()),
        f"tool point: {tool_point_in_last_body(plant, model).round(6).tolist()} m in {BODY_NAMES[-1]}",
        f"q0 = {list(Q0_DEG)} deg",
        f"tip at q0 (Drake): [{tip[0]:.4f}, {tip[1]:.4f}, {tip[2]:.4f}] m",
        f"tip at q0 (DH reference): {(np.round(tool_position(q0()), 4) + 0.0).tolist()} m",
    ]
    return "\n".join(lines)
