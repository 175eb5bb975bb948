"""The person's motion source: a SceneGraph geometry source that poses the body parts.

The person is prescribed, not simulated: their pose θ(t) comes from keyframes
(person/motions.py), and the body's capsules and spheres (person/body.py)
follow it. Drake's native way to move geometry by a prescribed law is a
geometry source of its own: this block registers a frame per body part in
SceneGraph and outputs their poses (a FramePoseVector on "geometry_pose",
connected to SceneGraph's source pose port). A model in the MultibodyPlant
would add the person's joints to the arm's state and integrate them as
dynamics, and the plant would then want their contacts; here the plant does
not see the person at all (robot/lwa4.py) and SceneGraph's distance queries do.

With a bite to take (person.take_bite, person/bite_transfer.py), the block reads the plant's
body poses on "body_poses" (the tool point: `set_tool`) every CHECK_PERIOD_S; its discrete
state [since when the spoon has arrived with him at rest, when the lean began] (NaN: not
yet) starts the lean once that has lasted the dwell, and pauses his own motion while he
takes the bite. Unconnected, no bite.

A tracked person (`tracked=True`, the controller's model in a process of its own,
hardware/) takes [θ, θ̇, θ̈] on its "skeleton" input, as a skeleton tracker would give
them, in place of the motion's keyframes; the outputs are the same functions of it.

Outputs (each a function of time only, or of the skeleton input):
  geometry_pose  the parts' frames, for SceneGraph (and Meshcat through it);
  body_motion    per avoided part [start, end, their velocities, their
                 accelerations] (18), in the order of `obstacles`, for the
                 objective block's obstacle_motion input;
  pose           [θ, θ̇] (POSE_NAMES), for the log;
  skeleton       [θ, θ̇, θ̈], what a tracker of this person would publish.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    Capsule,
    FramePoseVector,
    GeometryFrame,
    GeometryInstance,
    MakePhongIllustrationProperties,
    ProximityProperties,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem

from lwa4_drake.common.caching import declare_result_cache
from lwa4_drake.geometry.critical_points import MOTION_SIZE, Obstacle
from lwa4_drake.person.anthropometry import Percentile, dimensions
from lwa4_drake.person.bite_transfer import (
    CHECK_PERIOD_S,
    TakeBite,
    at_rest,
    own_time,
    spoon_arrived,
    take_bite_motion,
)
from lwa4_drake.person.body import POSE_NAMES, SeatedBody
from lwa4_drake.person.motions import KeyframeMotion, MotionKind, make_motion

SKIN_RGBA = np.array([0.87, 0.7, 0.58, 1.0])


class PersonMotion(LeafSystem):
    def __init__(self, scene_graph: SceneGraph, body: SeatedBody, motion: KeyframeMotion,
                 avoided: Sequence[str], tracked: bool = False, bite: TakeBite | None = None,
                 standoff: float = 0.0) -> None:
        """Register the body's parts in `scene_graph` (illustration for all, proximity for the
        `avoided` ones, which become the moving `obstacles`); `tracked`: posed from the
        skeleton input, not from `motion`; `bite`: the person takes the bite the spoon holds
        `standoff` (m) in front of his mouth."""
        super().__init__()
        self.body, self.motion, self.bite = body, motion, None if tracked else bite
        self.tool: tuple[int, np.ndarray] | None = None
        self.source_id = scene_graph.RegisterSource("person")
        self.frame_ids, self.obstacles = [], []
        avoided_rows = []
        for row, part in enumerate(body.parts):
            frame = scene_graph.RegisterFrame(self.source_id, GeometryFrame(part.name))
            shape = Capsule(part.radius, part.length) if part.length > 0 else Sphere(part.radius)
            instance = GeometryInstance(RigidTransform(), shape, f"person_{part.name}")
            instance.set_illustration_properties(MakePhongIllustrationProperties(SKIN_RGBA))
            if part.name in avoided:
                instance.set_proximity_properties(ProximityProperties())
            geometry_id = scene_graph.RegisterGeometry(self.source_id, frame, instance)
            self.frame_ids.append(frame)
            if part.name in avoided:
                unknown = np.full(3, np.nan)  # the segment comes from the motion, each tick
                self.obstacles.append(Obstacle(part.name, unknown, unknown, part.radius,
                                               geometry_id, moving=True))
                avoided_rows.append(row)
        rows = np.array(avoided_rows, dtype=int)
        num_poses = len(POSE_NAMES)
        if tracked:
            skeleton = self.DeclareVectorInputPort("skeleton", 3 * num_poses)
        if self.bite is not None:
            self._declare_bite(standoff)

        def compute(context):
            if tracked:
                pose, rate, acceleration = np.split(skeleton.Eval(context), 3)
            else:
                pose, rate, acceleration = self.own_motion(context)
            return body.segments(pose, rate, acceleration)[rows].ravel(), np.concatenate(
                [pose, rate, acceleration])

        # the control tick reads body_motion only; the frames' poses are built when
        # SceneGraph's poses are asked for (a visualizer, a query), not every tick
        result = declare_result_cache(self, "person_pose", compute)

        def geometry_pose(context, output) -> None:
            rotations, translations = body.frames(result.Eval(context)[1][:num_poses])
            poses = output.get_mutable_value()
            poses.clear()
            for frame, R, p in zip(self.frame_ids, rotations, translations, strict=True):
                poses.set_value(frame, RigidTransform(RotationMatrix(R), p))

        self.DeclareAbstractOutputPort(
            "geometry_pose", lambda: AbstractValue.Make(FramePoseVector()), geometry_pose)
        self.DeclareVectorOutputPort(
            "body_motion", MOTION_SIZE * len(rows),
            lambda context, out: out.SetFromVector(result.Eval(context)[0]))
        self.DeclareVectorOutputPort(
            "pose", 2 * num_poses,
            lambda context, out: out.SetFromVector(result.Eval(context)[1][:2 * num_poses]))
        self.DeclareVectorOutputPort(
            "skeleton", 3 * num_poses,
            lambda context, out: out.SetFromVector(result.Eval(context)[1]))

    def set_tool(self, body_index: int, point: np.ndarray) -> None:
        """The tool point: `point` (m) on the plant's body `body_index` (its "body_poses")."""
        self.tool = (int(body_index), np.asarray(point, dtype=float))

    def own_motion(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(θ, θ̇, θ̈) at the context's time: the motion, paused for the bite's lean once
        begun, and the lean."""
        t = context.get_time()
        if self.bite is None:
            return self.motion(t)
        began = context.get_discrete_state(self._bite_state).get_value()[1]
        pose, rate, acceleration = self.motion(own_time(t, began, self.bite.duration))
        if np.isfinite(began):
            lean = self._lean(t - began)
            pose, rate, acceleration = pose + lean[0], rate + lean[1], acceleration + lean[2]
        return pose, rate, acceleration

    def _declare_bite(self, standoff: float) -> None:
        """The body_poses input, the state [arrived since, lean began] and its check."""
        self._lean = take_bite_motion(self.body, self.bite, 0.0)
        poses = self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self._bite_state = self.DeclareDiscreteState(np.full(2, np.nan))

        def check(context, state) -> None:
            since, began = context.get_discrete_state(self._bite_state).get_value()
            if np.isfinite(began) or self.tool is None or not poses.HasValue(context):
                return
            body_index, point = self.tool
            tool_point = poses.Eval(context)[body_index].multiply(point)
            pose, rate, _ = self.own_motion(context)
            t = context.get_time()
            if not (at_rest(rate) and spoon_arrived(self.body, pose, rate, standoff,
                                                     tool_point)):
                since = np.nan
            elif not np.isfinite(since):
                since = t
            if np.isfinite(since) and t - since >= self.bite.dwell - 1e-9:
                began = t
            state.get_mutable_vector(self._bite_state).SetFromVector([since, began])

        self.DeclarePeriodicDiscreteUpdateEvent(CHECK_PERIOD_S, 0.0, check)

        def taken(context, output) -> None:
            began = context.get_discrete_state(self._bite_state).get_value()[1]
            output.SetAtIndex(0, float(context.get_time() >= began + self.bite.withdrawal))

        # what the arm's force-torque sensor feels (ADA: 1 N; FEAST: 0.1 N·m): the food
        # taken off the spoon, when he begins to withdraw
        self.DeclareVectorOutputPort("bite_taken", 1, taken,
                                     prerequisites_of_calc={self.time_ticket(),
                                                            self.xd_ticket()})


def seated_body(spec) -> SeatedBody:
    """The scenario's person (a PersonSpec) as a SeatedBody."""
    return _seated_body(spec.percentile, spec.seat_position, spec.seat_yaw_deg)


def _seated_body(percentile: str, seat_position, seat_yaw_deg: float) -> SeatedBody:
    return SeatedBody(dimensions(Percentile(percentile)), np.asarray(seat_position, dtype=float),
                      np.radians(seat_yaw_deg))


def person_and_motion(spec) -> tuple[SeatedBody, KeyframeMotion]:
    """The body and the motion of a PersonSpec. Built once for each distinct section: the
    scenario's check and the diagram share them (a random motion takes some 30 ms)."""
    return _person_and_motion(spec.percentile, tuple(spec.seat_position), spec.seat_yaw_deg,
                              spec.motion, spec.motion_start, spec.seed, spec.max_speed)


@functools.lru_cache(maxsize=16)
def _person_and_motion(percentile: str, seat_position: tuple[float, ...], seat_yaw_deg: float,
                       motion: str, motion_start: float, seed: int,
                       max_speed: float) -> tuple[SeatedBody, KeyframeMotion]:
    body = _seated_body(percentile, seat_position, seat_yaw_deg)
    return body, make_motion(MotionKind(motion), motion_start, seed, max_speed, body)


def person_motion(scene_graph: SceneGraph, spec, tracked: bool = False) -> PersonMotion:
    """The motion source of a scenario's `person:` section (a PersonSpec); `tracked`: posed
    from its skeleton input."""
    body, motion = person_and_motion(spec)
    return PersonMotion(scene_graph, body, motion, spec.parts, tracked, take_bite(spec),
                        spec.spoon_standoff)


def take_bite(spec) -> TakeBite | None:
    """The bite a PersonSpec's person takes (person.take_bite), leaning in by the standoff
    (None without one, or for a tracked person: the skeleton poses him)."""
    b = spec.take_bite
    if not b.enabled:
        return None
    return TakeBite(b.dwell, b.lean_in, b.hold, b.withdraw, spec.spoon_standoff)
