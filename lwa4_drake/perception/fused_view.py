"""The scene as two cameras see it: the body camera's tracks, with a face camera's for the head.

A feeding arm watches the face with a camera of its own, faster and nearer than the one that
sees the body (a depth camera of the RealSense class: 60-90 Hz, 20-33 ms; FEAST's inside-mouth
transfer re-reads the head pose every 10 ms). Each camera is an ObservedScene
(perception/observer.py) with its own rate, latency and noise; this block takes each obstacle's
track and each pair's margin from the camera that watches it, so the head's pairs (the
tool–face pair among them) get the face camera's own error bound. The view is stale when either
camera is. Its outputs are ObservedScene's, by the same names, so the control is wired to one
view whatever the cameras.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from lwa4_drake.geometry.critical_points import MOTION_SIZE
from lwa4_drake.perception.observer import PERCEPTION_LOG_SIZE


class FusedView(LeafSystem):
    """Inputs `body_*` and `face_*` (each camera's estimated_motion, pair_margin, stale) and
    `body_log` (the body camera's perception_log, passed on); outputs `estimated_motion`,
    `pair_margin`, `stale` and `perception_log`. `face_obstacles` (m,) marks the obstacles the
    face camera watches, `pair_obstacle` (p,) each pair's obstacle."""

    def __init__(self, face_obstacles: np.ndarray, pair_obstacle: np.ndarray) -> None:
        super().__init__()
        face = np.asarray(face_obstacles, dtype=bool)
        m, p = face.size, len(pair_obstacle)
        face_rows = np.repeat(face, MOTION_SIZE)
        face_pairs = face[np.asarray(pair_obstacle, dtype=np.int64)]
        ports = {}
        for camera in ("body", "face"):
            ports[camera] = (self.DeclareVectorInputPort(f"{camera}_motion", m * MOTION_SIZE),
                             self.DeclareVectorInputPort(f"{camera}_margin", p),
                             self.DeclareVectorInputPort(f"{camera}_stale", 1))
        log = self.DeclareVectorInputPort("body_log", PERCEPTION_LOG_SIZE)

        def pick(index: int, chosen: np.ndarray):
            def calc(context, out) -> None:
                out.SetFromVector(np.where(chosen, ports["face"][index].Eval(context),
                                           ports["body"][index].Eval(context)))
            return calc

        def stale(context, out) -> None:
            out.SetFromVector(np.maximum(ports["body"][2].Eval(context),
                                         ports["face"][2].Eval(context)))

        self.DeclareVectorOutputPort("estimated_motion", m * MOTION_SIZE, pick(0, face_rows))
        self.DeclareVectorOutputPort("pair_margin", p, pick(1, face_pairs))
        self.DeclareVectorOutputPort("stale", 1, stale)
        self.DeclareVectorOutputPort("perception_log", PERCEPTION_LOG_SIZE,
                                     lambda context, out: out.SetFromVector(log.Eval(context)))
