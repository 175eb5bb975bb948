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

from lwa4_drake.common.atomic import write_atomically  # noqa: E402
from lwa4_drake.common.runs import true_runs  # noqa: E402
from lwa4_drake.control.path_scaling import SCHEDULED_S_INDEX  # noqa: E402
from lwa4_drake.perception.observer import AGE, STALE  # noqa: E402
from lwa4_drake.person.contact_monitor import ApproachSpeeds  # noqa: E402
from lwa4_drake.person.separation_monitor import SeparationMonitor  # noqa: E402
from lwa4_drake.results.perception_metrics import distance_errors  # noqa: E402
from lwa4_drake.simulation.timeseries import TimeSeries  # noqa: E402

LINK_TWO = "link2/"
#: Legends sit beside their axes, in columns of at most LEGEND_ROWS entries (a person's 48
#: pairs: three), each widening the figure by LEGEND_COLUMN_IN: they hide no data, and
#: matplotlib need not search a long run's samples for a free corner (loc="best", which
#: warns when that is slow).
LEGEND_ROWS = 18
LEGEND_COLUMN_IN = 1.5


def _legend(ax, **kwargs) -> None:
    """`ax`'s legend beside it, to the right (the layout makes room)."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kwargs)


def _save(fig, path: Path) -> Path:
    fig.set_layout_engine("constrained")
    write_atomically(path, lambda tmp: fig.savefig(tmp, format="png", dpi=110))
    plt.close(fig)
    return path


def _time_plot(series: TimeSeries, path: Path, columns: np.ndarray, labels: list[str],
               ylabel: str, title: str) -> Path:
    """One line per column of `columns` against time."""
    legend_columns = -(-len(labels) // LEGEND_ROWS)
    fig, ax = plt.subplots(figsize=(7 + LEGEND_COLUMN_IN * legend_columns, 3.6))
    for column, label in zip(columns.T, labels, strict=True):
        ax.plot(series.t, column, label=label, lw=2 if label.startswith(LINK_TWO) else 1)
    ax.set(xlabel="t (s)", ylabel=ylabel, title=title)
    if labels:
        _legend(ax, ncol=legend_columns, fontsize=8 if legend_columns == 1 else 7)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def tracking_error(series: TimeSeries, path: Path) -> Path:
    """Fig. 12: main-task error components and norm (mm)."""
    norm = np.linalg.norm(series.task_error, axis=1, keepdims=True)
    return _time_plot(series, path, 1e3 * np.hstack([series.task_error, norm]),
                      ["e_x", "e_y", "e_z", "|e|"], "tracking error (mm)",
                      "Main-task error (Fig. 12)")


def tracking_error_ablation(runs: Mapping[str, TimeSeries], tolerance: float,
                            path: Path) -> Path:
    """|e| of several runs on a log scale, with the paper's Fig. 12 tolerance."""
    fig, ax = plt.subplots(figsize=(7 + LEGEND_COLUMN_IN, 3.6))
    for label, series in runs.items():
        ax.semilogy(series.t, 1e3 * np.linalg.norm(series.task_error, axis=1), label=label)
    ax.axhline(1e3 * tolerance, color="r", lw=0.8, ls="--", label="paper: < 0.2 mm after 4 s")
    ax.set(xlabel="t (s)", ylabel="|e| (mm)", title="Where the tracking error comes from")
    _legend(ax, fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return _save(fig, path)


def joint_velocities(series: TimeSeries, path: Path) -> Path:
    """Fig. 13: joint velocities."""
    labels = [f"q̇{j + 1}" for j in range(series.qdot.shape[1])]
    return _time_plot(series, path, series.qdot, labels, "joint velocity (rad/s)",
                      "Joint velocities (Fig. 13)")


def null_space_error(series: TimeSeries, path: Path) -> Path:
    """Fig. 15: norm of the null-space velocity error ė_N (12)."""
    norm = np.linalg.norm(series.null_space_error, axis=1, keepdims=True)
    return _time_plot(series, path, norm, ["|ė_N|"], "|ė_N| (rad/s)",
                      "Null-space velocity error (Fig. 15)")


def distances(series: TimeSeries, path: Path) -> Path:
    """Per-pair distances over time (Figs 9, 10, 16 style; link two drawn bold)."""
    return _time_plot(series, path, 1e3 * series.distances, series.pair_keys, "distance (mm)",
                      "Link-obstacle distances")


def tip_path(series: TimeSeries, path: Path) -> Path:
    """Fig. 11: desired and measured tip position."""
    fig, ax = plt.subplots(figsize=(7 + LEGEND_COLUMN_IN, 3.6))
    for i, axis in enumerate("xyz"):
        line, = ax.plot(series.t, series.x_desired[:, i], "--", label=f"{axis}_d")
        ax.plot(series.t, series.tip_position[:, i], color=line.get_color(), lw=1, label=axis)
    ax.set(xlabel="t (s)", ylabel="tip position (m)", title="Desired task-space path (Fig. 11)")
    _legend(ax, fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def safety_filter(series: TimeSeries, path: Path) -> Path:
    """The safety filter's activity: its stage and the least exact distance over time."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 4.6), sharex=True)
    top.step(series.t, series.safety[:, 0], where="post", lw=1)
    top.set(ylabel="stage", yticks=range(7), title="Safety filter (control/safety/system.py)")
    top.set_yticklabels(["inactive", "null space", "task yields", "no speed rows",
                         "least violation", "passed on", "limits softened"], fontsize=8)
    bottom.plot(series.t, 1e3 * series.capsule_distances.min(axis=1), lw=1)
    bottom.set(xlabel="t (s)", ylabel="least distance (mm)")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    return _save(fig, path)


RUN_FIGURES = {
    "tip_path.png": tip_path,
    "tracking_error.png": tracking_error,
    "joint_velocities.png": joint_velocities,
    "null_space_error.png": null_space_error,
    "distances.png": distances,
}


def path_progress(series: TimeSeries, path: Path) -> Path:
    """s(t) of a scaled path against the nominal schedule's, and the path speed: where the
    filter slowed, stopped or backed off the task (control/path_scaling.py)."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7 + LEGEND_COLUMN_IN, 5), sharex=True)
    top.plot(series.t, series.path[:, SCHEDULED_S_INDEX], "--", color="0.5",
             label="nominal schedule")
    top.plot(series.t, series.path[:, 0], label="scaled path")
    top.set(ylabel="s (m)", title="Path-speed scaling")
    _legend(top, fontsize=8)
    bottom.plot(series.t, series.path[:, 1])
    bottom.axhline(0.0, color="r", lw=0.8)
    bottom.set(xlabel="t (s)", ylabel="ṡ (m/s)")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    return _save(fig, path)


def perception_figure(series: TimeSeries, path: Path, activation: float) -> Path:
    """A perceived run: above, the pair that came nearest its d_s on the truth, its
    true and its seen distance against d_s and d_s + margin (what the filter held the seen one
    to); below, over the pairs within the activation distance, the most the truth was nearer
    than seen, against that pair's margin. Stale views are shaded."""
    error, near = distance_errors(series, activation)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7 + LEGEND_COLUMN_IN, 6.5), sharex=True)
    k = int(np.argmin((series.capsule_distances - series.pair_clearances).min(axis=0)))
    d_s, margin = series.pair_clearances[k], series.perception_margin[:, k]
    seen = np.where(series.perceived_distances[:, k] < 10.0, series.perceived_distances[:, k],
                    np.nan)  # before the first frame a track is far away
    top.plot(series.t, 1e3 * series.capsule_distances[:, k], lw=1.5, label="true distance")
    top.plot(series.t, 1e3 * seen, lw=1, label="seen distance")
    top.axhline(1e3 * d_s, color="r", lw=0.8, label="d_s")
    top.plot(series.t, 1e3 * (d_s + margin), color="r", lw=0.5, ls="--",
             label="d_s + margin\n(the seen distance's floor)")
    top.set(ylabel="distance (mm)", title=f"{series.pair_keys[k]}: nearest its clearance")
    closer = np.where(near, -error, -np.inf)
    worst = np.argmax(closer, axis=1)
    rows = np.arange(series.t.size)
    shown = near.any(axis=1) & np.isfinite(series.perception[:, AGE])  # from the first frame
    bottom.plot(series.t, 1e3 * np.where(shown, closer[rows, worst], np.nan), lw=1,
                label="truth nearer than seen\n(worst pair)")
    bottom.plot(series.t, 1e3 * np.where(shown, series.perception_margin[rows, worst], np.nan),
                lw=1, ls="--", label="that pair's margin")
    bottom.axhline(0.0, color="k", lw=0.6)
    bottom.set(xlabel="t (s)", ylabel="mm", title="The margin used against the error it had")
    stale = series.perception[:, STALE] > 0.5
    for ax in (top, bottom):
        for i, j in true_runs(stale):
            ax.axvspan(series.t[i], series.t[j - 1], color="0.8", alpha=0.5, lw=0)
        _legend(ax, fontsize=8)
        ax.grid(alpha=0.3)
        ax.title.set_fontsize(10)
    return _save(fig, path)


def run_figures(series: TimeSeries, folder: Path, separation: SeparationMonitor | None = None,
                approach: ApproachSpeeds | None = None, activation: float = 0.15) -> list[Path]:
    """All single-run figures into `folder` (the filter's only for a run that had it, the
    separation monitor's, with the robot's approach speeds, for a run with a person, the
    path's for a scaled path, the perception's for a perceived run; `activation`: the
    filter's activation distance)."""
    drawn = [draw(series, Path(folder) / name) for name, draw in RUN_FIGURES.items()]
    if series.safety.size and series.capsule_distances.size:
        drawn.append(safety_filter(series, Path(folder) / "safety_filter.png"))
    if series.path.size:
        drawn.append(path_progress(series, Path(folder) / "path_progress.png"))
    if separation is not None:
        drawn.append(separation_figure(separation, Path(folder) / "separation.png",
                                       approach=approach))
    if series.perception.size and series.capsule_distances.size:
        drawn.append(perception_figure(series, Path(folder) / "perception.png", activation))
    return drawn


def link_two_distance(series: TimeSeries, exact: bool = False) -> np.ndarray:
    """Smallest distance of link two to any obstacle, per sample: in the run's distance
    model, or on the exact capsules (`exact`, what decides a collision)."""
    columns = [k for k, key in enumerate(series.pair_keys) if key.startswith(LINK_TWO)]
    distances = series.capsule_distances if exact else series.distances
    return distances[:, columns].min(axis=1)


def escape_sweep(members: Sequence[tuple[float, TimeSeries]], path: Path,
                 variant: str = "") -> Path:
    """Fig. 16: distance of link two to the obstacle over time, one line per v_m."""
    fig, ax = plt.subplots(figsize=(7 + LEGEND_COLUMN_IN, 4))
    for value, series in members:
        ax.plot(series.t, 1e3 * link_two_distance(series), label=f"v_m = {value:g}")
    ax.axhline(0.0, color="r", lw=0.8)
    ax.set(xlabel="t (s)", ylabel="link two distance (mm)",
           title=f"Effect of the escape velocity (Fig. 16{', ' + variant if variant else ''})")
    _legend(ax, fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def speed_sweep(members: Sequence[tuple[float, TimeSeries]], path: Path) -> Path:
    """Fig. 17: distance of link two against the measured tip x, one line per task speed."""
    fig, ax = plt.subplots(figsize=(7 + LEGEND_COLUMN_IN, 4))
    for value, series in members:
        ax.plot(series.tip_position[:, 0], 1e3 * link_two_distance(series),
                label=f"peak speed {value:g} m/s")
    ax.invert_xaxis()
    ax.set(xlabel="measured tip x (m)", ylabel="link two distance (mm)",
           title="Effect of the task speed at v_m = 5 (Fig. 17)")
    _legend(ax, fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def link_two_comparison(runs: Mapping[str, TimeSeries], path: Path, columns: int = 2) -> Path:
    """Link two's distances per run, side by side (Figs 9 and 10; the drawbacks)."""
    rows = -(-len(runs) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=((4.6 + LEGEND_COLUMN_IN) * columns,
                                                     3.4 * rows), sharey=True, squeeze=False)
    for ax, (title, series) in zip(axes.ravel(), runs.items()):
        for k, key in enumerate(series.pair_keys):
            if key.startswith(LINK_TWO):
                ax.plot(series.t, 1e3 * series.distances[:, k], label=key)
        ax.axhline(0.0, color="r", lw=0.8)
        ax.set(title=title, xlabel="t (s)", ylabel="link two distance (mm)")
        ax.grid(alpha=0.3)
        _legend(ax, fontsize=8)
    for ax in axes.ravel()[len(runs):]:
        ax.set_visible(False)
    return _save(fig, path)


def separation_figure(result: SeparationMonitor, path: Path, max_parts: int = 5,
                      approach: ApproachSpeeds | None = None) -> Path:
    """ISO/TS 15066 SSM: each part's least separation (solid) and the protective distance
    it must keep (dashed, `part_protective_distance`), shaded where it is below; with
    more than `max_parts` parts, the ones with the worst margin d − S_p. With `approach`,
    a second panel for power and force limiting: the robot's speed towards the same parts
    (solid) against their permissible speeds (dashed), shaded where it is faster."""
    order = np.argsort(result.part_margin.min(axis=0)) if result.t.size else []
    shown_parts = list(order[:max_parts])
    fig, axes = plt.subplots(2 if approach else 1, 1, sharex=True, squeeze=False,
                             figsize=(7 + LEGEND_COLUMN_IN, 7 if approach else 4))
    ax = axes[0, 0]
    protective = result.part_protective_distance
    for n, i in enumerate(shown_parts):
        colour = f"C{n}"
        d, s_p = 1e3 * result.part_separation[:, i], 1e3 * protective[:, i]
        ax.plot(result.t, d, color=colour, lw=1.5, label=result.parts[i])
        ax.plot(result.t, s_p, color=colour, lw=1, ls="--")
        ax.fill_between(result.t, d, s_p, where=d < s_p, interpolate=True, color=colour,
                        alpha=0.25, lw=0)
    ax.plot([], [], color="k", lw=1.5, label="separation d")
    ax.plot([], [], color="k", lw=1, ls="--", label="protective distance S_p")
    ax.axhline(0.0, color="r", lw=0.8)
    ax.set(xlabel="t (s)", ylabel="distance (mm)",
           title="ISO/TS 15066 speed-and-separation monitor (not a certified safety function)")
    ax.title.set_fontsize(10)
    _legend(ax, fontsize=8)
    ax.grid(alpha=0.3)
    if approach:
        ax = axes[1, 0]
        for n, i in enumerate(shown_parts):
            j = approach.parts.index(result.parts[i])
            v, v_max = approach.speed[:, j], approach.limit[:, j]
            ax.plot(approach.t, v, color=f"C{n}", lw=1.2)
            ax.plot(approach.t, v_max, color=f"C{n}", lw=1, ls="--")
            ax.fill_between(approach.t, v, v_max, where=v > v_max, interpolate=True,
                            color=f"C{n}", alpha=0.3, lw=0)
        ax.plot([], [], color="k", lw=1.2, label="robot's speed\ntowards the part")
        ax.plot([], [], color="k", lw=1, ls="--",
                label="permissible speed\n(within the activation\ndistance; 0 inside d_s)")
        ax.axhline(0.0, color="k", lw=0.6)
        fastest = np.nanmax(np.abs(approach.speed[:, [approach.parts.index(result.parts[i])
                                                      for i in shown_parts]]), initial=0.0)
        top = max(3.0 * fastest, 0.3)  # the robot's speeds legible; higher limits run off
        ax.set(xlabel="t (s)", ylabel="speed (m/s)", ylim=(-top / 2, top),
               title="Power and force limiting (Annex A): the nearest link's approach")
        axes[0, 0].set_xlabel("")
        ax.title.set_fontsize(10)
        _legend(ax, fontsize=8)
        ax.grid(alpha=0.3)
    return _save(fig, path)
