"""Seeded random scenes: a straight task and sphere obstacles beside the arm's path.

(This is the "spheres" family; the "person" and "adversarial" families are
campaign/person_scenes.py.)

Scene i of seed S (and of the campaign's robot) depends on (S, i) only
(`numpy.random.default_rng([S, i])`), so a campaign of N scenes is the first N of any
larger one, and a scene is rebuilt exactly from its number. The rule, in order:

1. Task: a straight tip path from the tip at q0, length U(0.2, 0.5) m in a
   direction uniform on the sphere, trapezoidal at a peak speed U(0.1, 0.3) m/s
   and ACCELERATION. It must stay in the robot's reachable shell (reachable_shell:
   from its plant): every point of the path SHELL_FRACTIONS[0..1] of the reach from
   the shoulder and above MIN_HEIGHT, the end point within SHELL_FRACTIONS[2] of it
   (the LWA4: 0.25..0.70 m, 0.65 m from (0, 0, 0.3); it reaches 0.728 m and starts at
   0.69). Duration: the motion + SETTLE_S.
2. The method-free run: the scene without obstacles under the default law
   (strict, full N). A path whose run does not end "ok" with a task error below
   1 mm is drawn again.
3. Obstacles: 1..5, each beside one of the links between the first and the tool's
   (equally likely; the LWA4's paper links 2 and 3, the Gen3's upper arm and forearm) at a moment
   t uniform in the motion: at that sample the link's axis runs a → b; the
   centre is c + (R + r + δ) û with c = a + s (b − a), s ~ U(0.1, 0.9), û a unit
   vector perpendicular to the axis at a uniform angle, r ~ U(0, 0.03) m the
   obstacle's radius, R the link's, and the gap δ ~ U(−5, 15) mm. c is then the
   segment's nearest point, so the method-free run passes the obstacle at
   exactly δ: within 15 mm, or into it. A placement is rejected when, at q0,
   the obstacle is within START_CLEARANCE (30 mm) of any link's capsule.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump
from pydrake.multibody.tree import RevoluteJoint
from pydrake.systems.framework import DiagramBuilder

from lwa4_drake.common.atomic import write_text_atomically
from lwa4_drake.control.trajectory import TrapezoidalProfile
from lwa4_drake.robot.arm import Robot, robot
from lwa4_drake.simulation.scenario import Scenario, scenario_from_document
from lwa4_drake.simulation.scene import add_scene
from lwa4_drake.simulation.simulate import simulate

#: The shell's inner and outer radius and the end point's bound, as fractions of the reach
#: (rounded to the centimetre: 0.25, 0.70, 0.65 m for the LWA4, 0.31, 0.87, 0.80 for the Gen3).
SHELL_FRACTIONS = (0.34, 0.96, 0.89)
MIN_HEIGHT = 0.1
PATH_LENGTH_M = (0.2, 0.5)
PEAK_SPEED_M_S = (0.1, 0.3)
ACCELERATION = 0.5
SETTLE_S = 1.0
OBSTACLE_COUNT = (1, 5)
OBSTACLE_RADIUS_M = (0.0, 0.03)
GAP_M = (-0.005, 0.015)
AXIS_FRACTION = (0.1, 0.9)
START_CLEARANCE = 0.03
#: The method-free run must track its path to this (m), or the path is drawn again.
TRACKING_GATE_M = 1e-3
MAX_DRAWS = 200


def scene_name(index: int) -> str:
    return f"scene_{index:04d}"


@dataclass(frozen=True)
class LinkAxes:
    """Axis segments of the avoided links over a run (by their numbers): start a, end b
    (T, L, 3), radii (L,)."""

    links: tuple[int, ...]
    start: np.ndarray
    end: np.ndarray
    radius: np.ndarray

    def capsule_distance(self, sample: int, centre: np.ndarray, radius: float) -> np.ndarray:
        """Exact signed distance of a sphere to each link's capsule at one sample (L,)."""
        a, b = self.start[sample], self.end[sample]
        e = b - a
        s = np.clip(np.einsum("ij,ij->i", centre - a, e) / np.einsum("ij,ij->i", e, e), 0, 1)
        nearest = a + s[:, None] * e
        return np.linalg.norm(centre - nearest, axis=1) - self.radius - radius


def link_axes(positions: np.ndarray, robot_name: str = "lwa4") -> LinkAxes:
    """The robot's link capsule axes at each row of `positions` (from SceneGraph poses)."""
    builder = DiagramBuilder()
    scene = add_scene(builder, Scenario(robot=robot_name))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = scene.plant.GetMyMutableContextFromRoot(context)
    sg_context = scene.scene_graph.GetMyContextFromRoot(context)
    links = tuple(sorted(scene.capsules))
    capsules = [scene.capsules[link] for link in links]
    start = np.zeros((len(positions), len(links), 3))
    end = np.zeros_like(start)
    for i, q in enumerate(positions):
        scene.plant.SetPositions(plant_context, q)
        query = scene.scene_graph.get_query_output_port().Eval(sg_context)
        for k, capsule in enumerate(capsules):
            X = query.GetPoseInWorld(capsule.geometry_id)
            half = 0.5 * capsule.length * X.rotation().col(2)
            start[i, k], end[i, k] = X.translation() - half, X.translation() + half
    return LinkAxes(links, start, end, np.array([c.radius for c in capsules]))


@dataclass(frozen=True)
class Shell:
    """Where a campaign's paths run: inner..outer from the shoulder, ending within `end`."""

    shoulder: np.ndarray
    inner: float
    outer: float
    end: float

    def holds(self, points: np.ndarray) -> bool:
        r = np.linalg.norm(points - self.shoulder, axis=1)
        return bool((r >= self.inner).all() and (r <= self.outer).all() and r[-1] <= self.end
                    and (points[:, 2] >= MIN_HEIGHT).all())


def reachable_shell(arm: Robot) -> Shell:
    """The shell from the plant: the shoulder is the first joint whose axis is not the first
    joint's (to the mm), the reach its distance to the tool at q = 0 (the arm straight, for
    both shipped arms), the radii SHELL_FRACTIONS of it."""
    plant = arm.plant
    context = plant.CreateDefaultContext()
    joints = [plant.get_joint(index) for index in plant.GetJointIndices()
              if isinstance(plant.get_joint(index), RevoluteJoint)]
    frames = [joint.frame_on_child().CalcPoseInWorld(context) for joint in joints]
    axes = [X.rotation() @ joint.revolute_axis() for X, joint in zip(frames, joints, strict=True)]
    pitch = next(k for k, axis in enumerate(axes) if abs(axis @ axes[0]) < 1 - 1e-6)
    shoulder = np.round(frames[pitch].translation(), 3) + 0.0
    tool = plant.GetFrameByName(arm.tool_frame).CalcPoseInWorld(context).translation()
    reach = float(np.linalg.norm(tool - frames[pitch].translation()))
    inner, outer, end = (round(fraction * reach, 2) for fraction in SHELL_FRACTIONS)
    return Shell(shoulder, inner, outer, end)


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _task(rng: np.random.Generator, tip0: np.ndarray, shell: Shell) -> dict:
    """Draw a straight path in the reachable shell (rule 1)."""
    for _ in range(MAX_DRAWS):
        displacement = rng.uniform(*PATH_LENGTH_M) * _unit(rng)
        if shell.holds(tip0 + np.linspace(0, 1, 21)[:, None] * displacement):
            return {"displacement": [float(x) for x in displacement],
                    "peak_speed": float(rng.uniform(*PEAK_SPEED_M_S)),
                    "acceleration": ACCELERATION}
    raise RuntimeError("no path in the reachable shell")


def placement_links(arm: Robot) -> list[int]:
    """The numbers of the links between the first and the tool's (rule 3)."""
    tool = next(k for k, link in enumerate(arm.links, 1) if link.name == arm.tool_link)
    return list(range(2, tool))


def _obstacle(rng: np.random.Generator, axes: LinkAxes, moving: np.ndarray, name: str,
              links: list[int]) -> dict:
    """Place one sphere beside one of `links` at a random moment of the motion (rule 3)."""
    for _ in range(MAX_DRAWS):
        k = axes.links.index(int(rng.choice(links)))
        sample = int(rng.choice(moving))
        a, b = axes.start[sample, k], axes.end[sample, k]
        e_hat = (b - a) / np.linalg.norm(b - a)
        side = _unit(rng)
        side -= side.dot(e_hat) * e_hat
        side /= np.linalg.norm(side)
        radius = float(rng.uniform(*OBSTACLE_RADIUS_M))
        gap = float(rng.uniform(*GAP_M))
        centre = (a + rng.uniform(*AXIS_FRACTION) * (b - a)
                  + (axes.radius[k] + radius + gap) * side)
        if (axes.capsule_distance(0, centre, radius) >= START_CLEARANCE).all():
            return {"name": name, "position": [float(x) for x in centre], "radius": radius}
    raise RuntimeError("no obstacle placement clear of the arm at the start")


def scene_document(seed: int, index: int, robot_name: str = "lwa4") -> dict:
    """Scene `index` of `seed` for the robot `robot_name` as a scenario document (rules 1-3
    of the module docstring; its `robot` key is written unless it is the default)."""
    rng = np.random.default_rng([seed, index])
    arm = robot(robot_name)
    shell, links = reachable_shell(arm), placement_links(arm)
    tip0 = tip_at_q0(Scenario(robot=robot_name))
    for _ in range(MAX_DRAWS):
        document = {"name": scene_name(index),
                    "description": f"campaign scene {index} of seed {seed} (lwa4_drake.studies.campaign)"}
        if robot_name != Scenario.robot:
            document["robot"] = robot_name
        task = _task(rng, tip0, shell)
        motion = TrapezoidalProfile(float(np.linalg.norm(task["displacement"])),
                                    task["peak_speed"], task["acceleration"])
        document.update(duration=round(motion.duration + SETTLE_S, 3), trajectory=task)
        free = simulate(scenario_from_document(document, document["name"]))
        error = np.linalg.norm(free.task_error, axis=1)
        if free.status == "ok" and error.max() < TRACKING_GATE_M:
            break
    else:
        raise RuntimeError("no path that the method-free run tracks")
    axes = link_axes(free.q, robot_name)
    moving = np.flatnonzero((free.t > 0) & (free.t <= motion.duration))
    count = int(rng.integers(OBSTACLE_COUNT[0], OBSTACLE_COUNT[1] + 1))
    document["obstacles"] = [_obstacle(rng, axes, moving, f"ob{j + 1}", links)
                             for j in range(count)]
    return document


def tip_at_q0(scenario: Scenario) -> np.ndarray:
    """The tool point's position (m, world) at the scenario's q0."""
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    context = scene.plant.CreateDefaultContext()
    scene.plant.SetPositions(context, scenario.q0)
    tool = scene.plant.GetFrameByName(scenario.arm.tool_frame, scene.model)
    return tool.CalcPoseInWorld(context).translation()


#: Scene families: how a campaign draws its scenes (the person's motion of each person
#: family, campaign/person_scenes.py).
PERSON_FAMILIES = {"person": "meal", "adversarial": "random"}
FAMILIES = ("spheres", *PERSON_FAMILIES)


def write_scene(seed: int, index: int, folder: Path, family: str = "spheres",
                robot_name: str = "lwa4") -> Path:
    """Generate scene `index` of `family` for `robot_name` and save it as
    `folder`/scene_NNNN.yaml; returns the path."""
    path = Path(folder) / f"{scene_name(index)}.yaml"
    if family in PERSON_FAMILIES:
        from lwa4_drake.studies.campaign.person_scenes import person_scene_document

        document = person_scene_document(seed, index, scene_name(index),
                                         PERSON_FAMILIES[family], robot_name)
    else:
        document = scene_document(seed, index, robot_name)
    write_text_atomically(path, yaml_dump(document))
    return path
