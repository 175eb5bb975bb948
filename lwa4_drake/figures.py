"""Figures from saved TimeSeries (never a live simulator): the paper's Figs 9-17.

Every function writes one PNG atomically and returns its path.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from lwa4_drake.atomic import write_atomically  # noqa: E402
from lwa4_drake.simulate import TimeSeries  # noqa: E402

LINK_TWO = "link2/"


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    write_atomically(path, lambda tmp: fig.savefig(tmp, format="png", dpi=110))
    plt.close(fig)
    return path


def tracking_error(series: TimeSeries, path: Path) -> Path:
    """Fig. 12: main-task error components and norm (mm)."""
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for i, axis in enumerate("xyz"):
        ax.plot(series.t, 1e3 * series.task_error[:, i], label=f"e_{axis}")
    ax.plot(series.t, 1e3 * np.linalg.norm(series.task_error, axis=1), "k", lw=1, label="|e|")
    ax.set(xlabel="t (s)", ylabel="tracking error (mm)", title="Main-task error (Fig. 12)")
    ax.legend(ncol=4, fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def joint_velocities(series: TimeSeries, path: Path) -> Path:
    """Fig. 13: joint velocities."""
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for j in range(series.qdot.shape[1]):
        ax.plot(series.t, series.qdot[:, j], label=f"q̇{j + 1}")
    ax.set(xlabel="t (s)", ylabel="joint velocity (rad/s)", title="Joint velocities (Fig. 13)")
    ax.legend(ncol=7, fontsize=7)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def null_space_error(series: TimeSeries, path: Path) -> Path:
    """Fig. 15: norm of the null-space velocity error ė_N (12)."""
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.plot(series.t, np.linalg.norm(series.null_space_error, axis=1))
    ax.set(xlabel="t (s)", ylabel="|ė_N| (rad/s)", title="Null-space velocity error (Fig. 15)")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def distances(series: TimeSeries, path: Path, title: str = "Link-obstacle distances") -> Path:
    """Per-pair distances over time (Figs 9, 10, 16 style)."""
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for k, key in enumerate(series.pair_keys):
        ax.plot(series.t, 1e3 * series.distances[:, k], label=key, lw=2 if LINK_TWO in key else 1)
    ax.axhline(0.0, color="r", lw=0.8)
    ax.set(xlabel="t (s)", ylabel="distance (mm)", title=title)
    if series.pair_keys:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def tip_path(series: TimeSeries, path: Path) -> Path:
    """Fig. 11: desired and measured tip position."""
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for i, axis in enumerate("xyz"):
        line, = ax.plot(series.t, series.x_desired[:, i], "--", label=f"{axis}_d")
        ax.plot(series.t, series.tip_position[:, i], color=line.get_color(), lw=1, label=axis)
    ax.set(xlabel="t (s)", ylabel="tip position (m)", title="Desired task-space path (Fig. 11)")
    ax.legend(ncol=6, fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


RUN_FIGURES = {
    "tip_path.png": tip_path,
    "tracking_error.png": tracking_error,
    "joint_velocities.png": joint_velocities,
    "null_space_error.png": null_space_error,
    "distances.png": distances,
}


def run_figures(series: TimeSeries, folder: Path) -> list[Path]:
    """All single-run figures into `folder`."""
    return [draw(series, Path(folder) / name) for name, draw in RUN_FIGURES.items()]


def link_two_distance(series: TimeSeries) -> np.ndarray:
    """Smallest distance of link two to any obstacle, per sample."""
    columns = [k for k, key in enumerate(series.pair_keys) if key.startswith(LINK_TWO)]
    return series.distances[:, columns].min(axis=1)


def escape_sweep(members: Sequence[tuple[float, TimeSeries]], path: Path) -> Path:
    """Fig. 16: distance of link two to the obstacle over time, one line per v_m."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for value, series in members:
        ax.plot(series.t, 1e3 * link_two_distance(series), label=f"v_m = {value:g}")
    ax.axhline(0.0, color="r", lw=0.8)
    ax.set(xlabel="t (s)", ylabel="link two distance (mm)",
           title="Effect of the escape velocity (Fig. 16)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def speed_sweep(members: Sequence[tuple[float, TimeSeries]], path: Path) -> Path:
    """Fig. 17: distance of link two against the measured tip x, one line per task speed."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for value, series in members:
        ax.plot(series.tip_position[:, 0], 1e3 * link_two_distance(series),
                label=f"peak speed {value:g} m/s")
    ax.invert_xaxis()
    ax.set(xlabel="measured tip x (m)", ylabel="link two distance (mm)",
           title="Effect of the task speed at v_m = 5 (Fig. 17)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def link_two_comparison(runs: Mapping[str, TimeSeries], path: Path, columns: int = 2) -> Path:
    """Link two's distances per run, side by side (Figs 9 and 10; the drawbacks)."""
    rows = -(-len(runs) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.6 * columns, 3.4 * rows), sharey=True,
                             squeeze=False)
    for ax, (title, series) in zip(axes.ravel(), runs.items()):
        for k, key in enumerate(series.pair_keys):
            if key.startswith(LINK_TWO):
                ax.plot(series.t, 1e3 * series.distances[:, k], label=key)
        ax.axhline(0.0, color="r", lw=0.8)
        ax.set(title=title, xlabel="t (s)", ylabel="link two distance (mm)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    for ax in axes.ravel()[len(runs):]:
        ax.set_visible(False)
    return _save(fig, path)
