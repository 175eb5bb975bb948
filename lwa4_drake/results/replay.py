"""A self-contained Meshcat HTML replay of a saved run (no server, no internet).

The arm, obstacles and person come from the scenario's scene; the arm's
motion from the saved TimeSeries, the person's from their motion source at
each frame's time (the same prescribed motion the run saw), published frame by
frame into a Meshcat recording. The desired path (blue, as in the paper's
Fig. 14) and the tip's trace (red) are lines; each critical-point segment, from
the obstacle's nearest surface point to the link's, is drawn in the colour of
its distance band (red < 20 mm, orange < 50 mm, green beyond), animated with
the arm (for a body part, only while nearer than BODY_SEGMENT_RANGE_M: the
person has a dozen parts, four links each). Where the run had the safety
filter, a sphere at the tip shows the ticks where it acts: violet while it
changes the null-space motion only, red while the task yields, black while no
stage holds every clearance row. Where the path's speed was scaled, a cube at
the reference point x_d shows how: yellow while slowed below the schedule's speed,
orange while stopped, red while backing off. With a person, a shell over each body part
shows its state: amber within the filter's activation distance (where its ISO/TS 15066
power and force limits hold), red in contact, and the tool is a spoon: a handle from the tool
frame to the bowl at control.load_point, illustration geometry on the tool's body that the
visualizer moves with the arm. `Meshcat.StaticHtml()` then inlines everything into one file.
"""

from __future__ import annotations

import html
import logging
import re
import threading
from functools import cache
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    Box,
    Capsule,
    Cylinder,
    Ellipsoid,
    GeometryId,
    GeometryInstance,
    IllustrationProperties,
    Meshcat,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Rgba,
    Role,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import DiagramBuilder

from lwa4_drake.common.atomic import write_text_atomically
from lwa4_drake.person.body import POSE_NAMES
from lwa4_drake.person.motion_source import seated_body
from lwa4_drake.person.separation_monitor import pair_part
from lwa4_drake.results.path_metrics import nominal_speed
from lwa4_drake.simulation.scenario import Scenario
from lwa4_drake.simulation.scene import Scene, add_scene
from lwa4_drake.simulation.timeseries import TimeSeries

FRAMES_PER_SECOND = 30
#: Distance bands of the critical-point segments: (upper bound in m, colour).
DISTANCE_BANDS = (
    (0.02, Rgba(0.9, 0.1, 0.1, 1.0)),
    (0.05, Rgba(1.0, 0.55, 0.0, 1.0)),
    (np.inf, Rgba(0.1, 0.7, 0.2, 1.0)),
)
SEGMENT_RADIUS_M = 0.003
#: A link–body-part segment is drawn only while the distance is below this (m).
BODY_SEGMENT_RANGE_M = 0.15
#: The safety-filter marker: stage of control/safety/system.py -> colour (absent: hidden).
FILTER_MARKERS = {1: Rgba(0.55, 0.2, 0.85, 0.6), 2: Rgba(0.95, 0.1, 0.1, 0.6),
                  3: Rgba(0.95, 0.1, 0.1, 0.6), 4: Rgba(0.1, 0.1, 0.1, 0.8),
                  5: Rgba(0.1, 0.1, 0.1, 0.8), 6: Rgba(0.1, 0.1, 0.1, 0.8)}
#: The scaled path's marker at x_d: how the path moves against its schedule -> colour.
PATH_MARKERS = {"slowed": Rgba(0.95, 0.85, 0.1, 0.8), "stopped": Rgba(1.0, 0.5, 0.0, 0.8),
                "backing_off": Rgba(0.9, 0.1, 0.1, 0.8)}
PATH_MARKER_SIZE_M = 0.025
#: Path speeds (m/s) below this count as stopped; below 0.95 of the schedule's, slowed.
STOPPED_SPEED_M_S = 1e-3
SLOWED_FRACTION = 0.95
FILTER_MARKER_RADIUS_M = 0.03
#: A body part's state (person_states) -> the colour of a shell drawn over it (clear: none).
PART_STATE_COLOURS = {"near": Rgba(1.0, 0.75, 0.1, 0.45), "contact": Rgba(0.9, 0.1, 0.1, 0.7)}
#: The shell's radius beyond the part's (m).
PART_SHELL_MARGIN_M = 0.003
#: The spoon a person is served with: the handle's radius, the bowl's semi-axes across the
#: handle, through the bowl and along the handle (m), and its colour.
SPOON_HANDLE_RADIUS_M = 0.004
SPOON_BOWL_SEMI_AXES_M = (0.014, 0.005, 0.02)
SPOON_RGBA = Rgba(0.75, 0.75, 0.78, 1.0)
#: Every Meshcat path a replay draws under: the visualizer's and ours.
REPLAY_ROOTS = ("/drake", "/paths", "/critical", "/safety_filter", "/person_state")


def _segment_pose(start: np.ndarray, end: np.ndarray) -> tuple[RigidTransform, float]:
    """Pose of a unit-length z cylinder scaled to run from start to end, and that length."""
    axis = end - start
    length = float(np.linalg.norm(axis))
    if length < 1e-9:
        return RigidTransform(start), 1e-9
    z = axis / length
    helper = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    R = RotationMatrix(np.column_stack([x, np.cross(z, x), z]))
    return RigidTransform(R, (start + end) / 2), length


def register_spoon(scene: Scene, scenario: Scenario) -> list[GeometryId]:
    """Illustration geometry of the spoon on the tool's body, for a scenario with a person
    (the serving scenes): the handle from the tool frame's origin to the bowl at
    control.load_point (the tool frame), and the bowl there; [] without a person."""
    if not scenario.person.enabled:
        return []
    plant = scene.plant
    tool = plant.GetFrameByName(scenario.arm.tool_frame, scene.model)
    X_BT = tool.GetFixedPoseInBodyFrame()
    X_TH, length = _segment_pose(np.zeros(3), np.asarray(scenario.control.load_point))
    X_TB = RigidTransform(X_TH.rotation(), scenario.control.load_point)
    parts = (("spoon_handle", X_TH, Cylinder(SPOON_HANDLE_RADIUS_M, length)),
             ("spoon_bowl", X_TB, Ellipsoid(*SPOON_BOWL_SEMI_AXES_M)))
    frame = plant.GetBodyFrameIdOrThrow(tool.body().index())
    properties = IllustrationProperties()
    properties.AddProperty("phong", "diffuse", SPOON_RGBA)
    ids = []
    for name, X_TG, shape in parts:
        geometry = scene.scene_graph.RegisterGeometry(
            plant.get_source_id(), frame, GeometryInstance(X_BT @ X_TG, shape, name))
        scene.scene_graph.AssignRole(plant.get_source_id(), geometry, properties)
        ids.append(geometry)
    return ids


def record_replay(series: TimeSeries, scenario: Scenario, meshcat: Meshcat) -> None:
    """Draw the scene and record the run's motion into `meshcat`."""
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    register_spoon(scene, scenario)
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder, scene.scene_graph, meshcat,
        MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1 / FRAMES_PER_SECOND),
    )
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = scene.plant.GetMyContextFromRoot(context)
    visualizer_context = visualizer.GetMyContextFromRoot(context)

    meshcat.SetLine("/paths/desired", series.x_desired.T, 3.0, Rgba(0.1, 0.3, 0.95, 1.0))
    meshcat.SetLine("/paths/tip_trace", series.tip_position.T, 2.0, Rgba(0.9, 0.15, 0.15, 1.0))
    segments = [[f"/critical/{key.replace('/', '_')}/band{b}" for b in range(len(DISTANCE_BANDS))]
                for key in series.pair_keys]
    for paths in segments:
        for path, (_, rgba) in zip(paths, DISTANCE_BANDS, strict=True):
            meshcat.SetObject(path, Cylinder(SEGMENT_RADIUS_M, 1.0), rgba)

    markers = {stage: f"/safety_filter/stage{stage}" for stage in FILTER_MARKERS}
    filtered = series.safety.size > 0
    if filtered:
        for stage, path in markers.items():
            meshcat.SetObject(path, Sphere(FILTER_MARKER_RADIUS_M), FILTER_MARKERS[stage])

    path_state = path_states(series, scenario)
    for name, rgba in PATH_MARKERS.items():
        if path_state is not None:
            meshcat.SetObject(f"/paths/{name}", Box(*3 * [PATH_MARKER_SIZE_M]), rgba)

    parts = person_states(series, scenario)
    body = seated_body(scenario.person) if parts else None
    if body is not None:
        for part in body.parts:
            radius = part.radius + PART_SHELL_MARGIN_M
            for state, rgba in PART_STATE_COLOURS.items():
                if part.name in parts:
                    meshcat.SetObject(f"/person_state/{part.name}/{state}", Capsule(
                        radius, part.length) if part.length > 0 else Sphere(radius), rgba)

    moving = series.body_part_pairs
    meshcat.StartRecording(FRAMES_PER_SECOND, set_visualizations_while_recording=False)
    end = series.t[-1] if series.t.size else 0.0
    for t in np.arange(0.0, end + 1e-9, 1.0 / FRAMES_PER_SECOND):
        i = min(int(np.searchsorted(series.t, t)), series.t.size - 1)
        context.SetTime(t)
        scene.plant.SetPositions(plant_context, series.q[i])
        visualizer.ForcedPublish(visualizer_context)
        for k, paths in enumerate(segments):
            d, link_point = series.distances[i, k], series.critical_points[i, k]
            X, length = _segment_pose(link_point - d * series.directions[i, k], link_point)
            band = next(b for b, (upper, _) in enumerate(DISTANCE_BANDS) if d < upper)
            for b, path in enumerate(paths):
                meshcat.SetTransform(path, X, t)
                meshcat.SetProperty(path, "scale", [1.0, 1.0, length], t)
                meshcat.SetProperty(path, "visible", b == band and (
                    d < BODY_SEGMENT_RANGE_M or not moving[k]), t)
        if filtered:
            stage = int(series.safety[i, 0])
            for marker_stage, path in markers.items():
                meshcat.SetTransform(path, RigidTransform(series.tip_position[i]), t)
                meshcat.SetProperty(path, "visible", marker_stage == stage, t)
        if body is not None:
            rotations, origins = body.frames(series.person_pose[i, :len(POSE_NAMES)])
            for row, part in enumerate(body.parts):
                if part.name not in parts:
                    continue
                X = RigidTransform(RotationMatrix(rotations[row]), origins[row])
                for state in PART_STATE_COLOURS:
                    meshcat.SetTransform(f"/person_state/{part.name}/{state}", X, t)
                    meshcat.SetProperty(f"/person_state/{part.name}/{state}", "visible",
                                        parts[part.name][i] == state, t)
        if path_state is not None:
            for name in PATH_MARKERS:
                meshcat.SetTransform(f"/paths/{name}", RigidTransform(series.x_desired[i]), t)
                meshcat.SetProperty(f"/paths/{name}", "visible", path_state[i] == name, t)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    _frame_the_arm(meshcat, series)


def person_states(series: TimeSeries, scenario: Scenario) -> dict[str, np.ndarray]:
    """Per avoided body part, its state at each sample: "contact" (some link's capsule
    inside it), "near" (within the filter's activation distance, where its power and force
    limits hold) or "" (clear); empty without a person."""
    keys = series.body_part_keys
    if not keys:
        return {}
    capsule = series.capsule_distances[:, series.body_part_pairs]
    activation = scenario.safety.activation_distance
    states = {}
    for part in dict.fromkeys(pair_part(key) for key in keys):
        nearest = capsule[:, [pair_part(key) == part for key in keys]].min(axis=1)
        states[part] = np.select([nearest < 0.0, nearest < activation], ["contact", "near"], "")
    return states


def path_states(series: TimeSeries, scenario: Scenario) -> np.ndarray | None:
    """Per sample, how a scaled path moved: "slowed", "stopped", "backing_off" or "" (on
    schedule); None without path-speed scaling."""
    if not series.path.size:
        return None
    t = scenario.trajectory
    length = series.path[0, 3] / (1.0 if t.return_after is None else 2.0)
    s, s_dot = series.path[:, 0], series.path[:, 1]
    schedule = nominal_speed(s, length, t.peak_speed, t.acceleration)
    return np.select([s_dot < -STOPPED_SPEED_M_S,
                      (np.abs(s_dot) <= STOPPED_SPEED_M_S) & (schedule > STOPPED_SPEED_M_S),
                      s_dot < SLOWED_FRACTION * schedule],
                     ["backing_off", "stopped", "slowed"], "")


def _frame_the_arm(meshcat: Meshcat, series: TimeSeries) -> None:
    """Camera looking at the workspace from the front-left, arm and obstacles in view (from
    the side, arm and person both in view, when the run had a person)."""
    if series.person_pose.size:
        target = np.array([0.3, 0.0, 0.2])
        meshcat.SetCameraPose(camera_in_world=target + np.array([-0.2, -1.3, 0.35]),
                              target_in_world=target)
        return
    target = np.array([0.1, 0.0, 0.45])
    meshcat.SetCameraPose(camera_in_world=target + np.array([0.55, -0.7, 0.3]),
                          target_in_world=target)


@cache
def replay_meshcat() -> Meshcat:
    """The process's one Meshcat for replays, made on the main thread, cleared before each.

    A Meshcat must be used and destroyed on the thread that made it (Drake asserts it, and
    aborts the process). The replay's diagram holds its Meshcat in a reference cycle through
    the Python systems' callbacks, which only Python's cyclic collector frees, on whatever
    thread it runs: in a Jupyter kernel, not the main one (notebook 01's kernel died of
    it). One instance that lives as long as the process is never destroyed that way.
    """
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)  # not "Meshcat listening at ...": nobody will connect
    try:
        return Meshcat()
    finally:
        drake_log.setLevel(level)


def write_replay(series: TimeSeries, scenario: Scenario, path: Path) -> None:
    """Write the self-contained replay HTML atomically (on the main thread only: see
    replay_meshcat; a run folder written from another thread says so in its status)."""
    if threading.current_thread() is not threading.main_thread():
        raise RuntimeError("replays are written on the main thread only (Drake's Meshcat is "
                           "bound to the thread that made it): pass replay=False here")
    meshcat = replay_meshcat()
    for root in REPLAY_ROOTS:  # Meshcat.Delete("/") deletes nothing
        meshcat.Delete(root)
    meshcat.DeleteRecording()
    record_replay(series, scenario, meshcat)
    page = meshcat.StaticHtml()
    title = html.escape(f"lwa4_drake replay: {scenario.name}")
    page = re.sub(r"<title>[^<]*</title>", lambda _: f"<title>{title}</title>", page, count=1)
    write_text_atomically(path, page)
