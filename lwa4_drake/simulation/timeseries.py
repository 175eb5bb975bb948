"""TimeSeries: everything one run logged, saved as timeseries.npz and read back.

Every consumer after the run (metrics, figures, replay, campaign rows) reads this, never a
live simulator.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from lwa4_drake.common.atomic import write_atomically


@dataclass
class TimeSeries:
    """Everything a run logged, one row per log sample (pair axes: see pair_keys)."""

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    torque: np.ndarray
    tip_position: np.ndarray
    x_desired: np.ndarray
    task_error: np.ndarray
    null_space_error: np.ndarray
    damping: np.ndarray
    g: np.ndarray
    distances: np.ndarray  # (T, p), the scenario's distance model
    capsule_distances: np.ndarray  # (T, p), exact
    critical_points: np.ndarray  # (T, p, 3)
    directions: np.ndarray  # (T, p, 3)
    obstacle_centres: np.ndarray  # (p, 3) of static obstacles; NaN for a moving body part
    #: (T, 5) the safety filter's log (control/safety/system.py); (T, 0) without the filter.
    safety: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    distance_rates: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (T, p) ḋ
    #: (T, p) û·v_o: the speed at which the obstacle's critical point approaches the link.
    obstacle_rates: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    #: (T, 2·len(POSE_NAMES)) the person's [θ, θ̇] (person/body.py); (T, 0) without one.
    person_pose: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    #: (T, 8) the scaled path's [s, ṡ, s̈_nom, s_end, p′(s), the schedule's s]
    #: (control/path_scaling.py);
    #: (T, 0) without trajectory.time_scaling.
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    #: (K, 1 + n) the posture plan's [arc length, q*] (control/objective/guide.py); (0, 0)
    #: without avoidance.posture_plan.
    posture_plan: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    #: (p,) the safety clearance d_s each pair is held to (diagram.pair_clearances).
    pair_clearances: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: With perception (perception/observer.py), (T, PERCEPTION_LOG_SIZE) the observer's log,
    #: (T, p) the exact distances the control saw (the distance fields above are the truth's)
    #: and the margin each pair's d_s grew by; (T, 0) without.
    perception: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    perceived_distances: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    perception_margin: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    pair_keys: list[str] = field(default_factory=list)
    objective_gain: float = 0.0
    status: str = "ok"
    message: str = ""
    wall_time_s: float = 0.0

    @property
    def body_part_pairs(self) -> np.ndarray:
        """(p,) which pairs are a link and a moving body part (their centre is NaN)."""
        return np.isnan(self.obstacle_centres[:, 0])

    @property
    def body_part_keys(self) -> list[str]:
        """The pair keys of body_part_pairs, in order."""
        return [key for key, m in zip(self.pair_keys, self.body_part_pairs, strict=True) if m]

    def save(self, path: Path) -> None:
        """Write as .npz, atomically."""
        arrays = {f.name: np.asarray(getattr(self, f.name)) for f in fields(self)}

        def write(tmp: Path) -> None:
            with open(tmp, "wb") as stream:
                np.savez_compressed(stream, **arrays)

        write_atomically(path, write)

    @classmethod
    def load(cls, path: Path) -> TimeSeries:
        """Read a saved run (fields added since it was written take their defaults)."""
        with np.load(path) as data:
            values = {f.name: data[f.name] for f in fields(cls) if f.name in data.files}
        values["pair_keys"] = [str(k) for k in values["pair_keys"]]
        for name in ("objective_gain", "wall_time_s"):
            values[name] = float(values[name])
        for name in ("status", "message"):
            values[name] = str(values[name])
        return cls(**values)
