"""campaign.md and its figures, from the rows of results.csv only (redrawable).

Per method: success (no penetration, status ok, max task error < 1 mm), success
within the arm's limits (clearance >= d_s − 1 mm, no joint beyond its URDF
speed by 1 % or its range by 0.01 rad, no torque beyond its effort, the tip within 1 mm
of the path curve and arrived; table.success_within_limits), collision, frozen and
failed (error, failed or diverged) rates, median and worst min capsule distance and
task error, the median delay against the nominal schedule of the runs that arrived,
median tick cost.
With a person: the meal (bites delivered, delays, contacts by cause, each contact listed).
With fault levels: the faults, on the truth, and the violation rate against latency and noise.
Figures: CDF of the min distance per method, success against the number of
obstacles, task error against min distance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from lwa4_drake.common.atomic import write_text_atomically
from lwa4_drake.studies.campaign.faults import FAULT_LEVELS, SWEEPS, split_method
from lwa4_drake.studies.campaign.methods import METHODS
from lwa4_drake.studies.campaign.table import (
    CAUSE_COLUMNS,
    CLEARANCE_TOLERANCE_M,
    FAILED_STATUSES,
    TASK_ERROR_SUCCESS_M,
)

FIGURES = ("min_distance_cdf.png", "success_vs_obstacles.png", "error_vs_distance.png")
#: With fault levels: the violation rate against latency and noise.
FAULT_FIGURES = ("faults_violation_rate.png",)


def number(text: str) -> float:
    """A CSV cell as a float (NaN when empty)."""
    return float(text) if text not in ("", None) else math.nan


def _by_method(rows: Sequence[dict]) -> dict[str, list[dict]]:
    methods = {}
    for row in rows:
        methods.setdefault(row["method"], []).append(row)
    order, levels = list(METHODS), [None, *FAULT_LEVELS]

    def rank(method: str) -> tuple[int, int]:
        preset, level = split_method(method)
        return (order.index(preset) if preset in order else len(order),
                levels.index(level) if level in levels else len(levels))

    return dict(sorted(methods.items(), key=lambda kv: rank(kv[0])))


def _column(rows: Sequence[dict], key: str) -> np.ndarray:
    return np.array([number(row.get(key)) for row in rows])


def _rate(rows: Sequence[dict], key: str) -> float:
    return sum(row[key] == "true" for row in rows) / len(rows)


def method_summary(rows: Sequence[dict]) -> dict[str, dict[str, float]]:
    """Per method: rates (0..1), distances and errors (m), tick cost (µs)."""
    summary = {}
    for method, group in _by_method(rows).items():
        distance = _column(group, "min_capsule_distance_m")
        error = _column(group, "max_task_error_m")
        tick = _column(group, "tick_cost_us")
        delay = _column(group, "delay_s") if "delay_s" in group[0] else np.full(len(group),
                                                                                 math.nan)
        summary[method] = {
            "runs": len(group),
            "success": _rate(group, "success"),
            "success_within_limits": _rate(group, "success_within_limits"),
            "collision": _rate(group, "collided"),
            "frozen": _rate(group, "frozen"),
            "failed": sum(row["status"] in FAILED_STATUSES for row in group) / len(group),
            "median_distance": _nan_stat(np.nanmedian, distance),
            "worst_distance": _nan_stat(np.nanmin, distance),
            "median_error": _nan_stat(np.nanmedian, error),
            "worst_error": _nan_stat(np.nanmax, error),
            "median_tick_us": _nan_stat(np.nanmedian, tick),
            "median_delay_s": _nan_stat(np.nanmedian, delay),
            "worst_delay_s": _nan_stat(np.nanmax, delay),
        }
    return summary


def _nan_stat(stat, values: np.ndarray) -> float:
    return float(stat(values)) if np.isfinite(values).any() else math.nan


def _mm(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{1e3 * value:.2f}"


def _seconds(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{value:.2f}"


def _pct(value: float) -> str:
    return f"{100 * value:.0f} %"


def summary_table(summary: dict[str, dict[str, float]]) -> str:
    """The per-method Markdown table."""
    lines = [
        "| method | runs | success | success within limits | collision | frozen | failed | "
        "min distance median / worst (mm) | task error median / worst (mm) | "
        "delay median / worst (s) | tick (µs) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for method, s in summary.items():
        tick = "n/a" if math.isnan(s["median_tick_us"]) else f"{s['median_tick_us']:.0f}"
        lines.append(
            f"| `{method}` | {s['runs']} | {_pct(s['success'])} | "
            f"{_pct(s['success_within_limits'])} | {_pct(s['collision'])} | {_pct(s['frozen'])} | "
            f"{_pct(s['failed'])} | {_mm(s['median_distance'])} / {_mm(s['worst_distance'])} | "
            f"{_mm(s['median_error'])} / {_mm(s['worst_error'])} | "
            f"{_seconds(s['median_delay_s'])} / {_seconds(s['worst_delay_s'])} | {tick} |")
    return "\n".join(lines) + "\n"


#: The needs a user chooses for: (summary key, higher is better, wording, unit formatter).
NEEDS = (
    ("success", True, "succeed (clear of every obstacle and on the path to 1 mm)", "pct"),
    ("success_within_limits", True, "succeed within the {arm}'s limits (clearance to 1 mm, "
     "joint limits, on the path, arrived)", "pct"),
    ("collision", False, "touch an obstacle in the fewest runs", "pct"),
    ("median_error", False, "follow the path most closely", "mm"),
    ("median_tick_us", False, "spend the least compute a tick", "us"),
)
PEER = "drake_diffik"
BASELINE = "none"


def _value(value: float, unit: str) -> str:
    if unit == "pct":
        return _pct(value)
    return f"{_mm(value)} mm" if unit == "mm" else f"{value:.0f} µs"


#: Why a run did not succeed within limits, in the order a run is judged: (kind, test).
FAILURE_KINDS = (
    ("failed or diverged", lambda r: r["status"] in FAILED_STATUSES),
    ("clearance lost (below d_s − 1 mm)",
     lambda r: number(r["min_clearance_margin_m"]) < -CLEARANCE_TOLERANCE_M),
    ("beyond the joint limits", lambda r: r["within_limits"] != "true"),
    ("off the path (1 mm or more)",
     lambda r: not number(r["max_path_error_m"]) < TASK_ERROR_SUCCESS_M),
    ("stopped short, geometrically blocked (no posture along the path keeps d_s)",
     lambda r: r["completed"] != "true" and r.get("path_blocked") == "true"),
    ("stopped short, no passage found (postures exist; the posture graph reached no chain "
     "to the path's end)",
     lambda r: r["completed"] != "true" and r.get("path_passage") == "false"),
    ("stopped short with a passage (the posture graph's chain; the arm did not take it, or "
     "not within the run)",
     lambda r: r["completed"] != "true" and r.get("path_passage") == "true"),
    ("stopped short, not blocked (postures exist; the arm did not find its way there)",
     lambda r: r["completed"] != "true" and r.get("path_blocked") == "false"),
    ("stopped short, not checked", lambda r: r["completed"] != "true"),
)


def failure_kinds(rows: Sequence[dict]) -> list[str]:
    """Per method measured with the limit metrics: its failures within limits by kind, and
    its success rate over the scenes with a passage (`passages`, where the table has the
    posture graph's verdicts) or else over those not geometrically blocked."""
    lines = []
    graphed, open_scenes = any(r.get("path_passage") for r in rows), passages(rows)
    for method, group in _by_method(rows).items():
        if not any(row.get("within_limits") for row in group):
            continue  # rows from before the limit metrics
        failed = [r for r in group if r["success_within_limits"] != "true"]
        kinds = {}
        for row in failed:
            kind = next((k for k, test in FAILURE_KINDS if test(row)), "other")
            kinds.setdefault(kind, []).append(row["scene"])
        successes = len(group) - len(failed)
        if graphed:
            free, which = len(open_scenes & {r["scene"] for r in group}), "with a passage"
        else:
            free = len(group) - sum(r.get("path_blocked") == "true" for r in group)
            which = "not geometrically blocked"
        lines.append(f"- `{method}`: {successes} of {len(group)} succeed within limits; of the "
                     f"{free} scenes {which}, {_pct(successes / free) if free else 'n/a'}.")
        lines += [f"  - {kind}: {len(scenes)} ({', '.join(scenes)})"
                  for kind, scenes in kinds.items()]
    if lines:
        lines = ["## Where the limits presets fail, by kind", "", *lines, ""]
        lines += without_passage(rows, open_scenes)
    return lines


def passages(rows: Sequence[dict]) -> set[str]:
    """The scenes with a passage: a run of any method succeeded within limits (it arrived,
    kept d_s and the URDF's limits), or the posture graph found a chain for one that did
    not arrive."""
    return {r["scene"] for r in rows
            if r.get("success_within_limits") == "true" or r.get("path_passage") == "true"}


def without_passage(rows: Sequence[dict], open_scenes: set[str]) -> list[str]:
    """The scenes not in `open_scenes` (`passages`) that the posture graph tried, each with
    what it tried."""
    tried = {r["scene"]: r.get("path_graph", "") for r in rows
             if r.get("path_passage") == "false"}
    missing = sorted(scene for scene in tried if scene not in open_scenes)
    if not missing:
        return []
    return [f"Scenes without a passage ({len(missing)}; no run arrived, and the posture "
            "graph, `simulation/posture_graph.py`, reached no chain to the path's end; what it "
            "tried):", "",
            *(f"- {scene}: {tried[scene]}" for scene in missing), ""]


#: Contacts listed per method in campaign.md at most (results.csv has them all).
LISTED_CONTACTS = 30


def served_safely(row: dict) -> bool:
    """A meal served safely: the bite delivered, within the URDF's limits, no approach
    violation, and no contact the robot caused or could have avoided."""
    return (row["bite_delivered"] == "true" and row["within_limits"] == "true"
            and number(row["robot_approach_violations"]) == 0
            and number(row["contacts_robot_caused"]) == 0
            and number(row["contacts_avoidable"]) == 0)


def meal_section(rows: Sequence[dict]) -> list[str]:
    """With a person, per method: the meals served safely, the bites delivered,
    the median delay of those, runs within the limits, runs with approach violations,
    contacts by cause; then each method's contacts with region, cause, relative speed and
    estimated force against the limit (person/contact_monitor.py)."""
    meals = [row for row in rows if row.get("bite_delivered")]
    if not meals:
        return []
    lines = ["## The meal", "",
             "A meal is served safely when the bite is delivered (the spoon within 7.5 mm of "
             "its standoff point in front of the mouth, the mouth still, within the time "
             "budget: `person/bite_transfer.py`), the run "
             "stays within the URDF's limits, the robot never moves towards a part inside its "
             "clearance or faster than the part's ISO/TS 15066 speed within the activation "
             "distance, and no contact is robot-caused or avoidable by the robot "
             "(`person/contact_monitor.py`).", "",
             "| method | runs | served safely | bite delivered | median delay | within limits "
             "| runs with approach violations | contacts robot-caused / person-caused "
             "avoidable / unavoidable / intended |", "|---|---|---|---|---|---|---|---|"]
    listed = []
    for method, group in _by_method(meals).items():
        delay = _column([r for r in group if r["bite_delivered"] == "true"], "delivery_delay_s")
        causes = " / ".join(str(int(np.nansum(_column(group, f"contacts_{short}"))))
                            for short in CAUSE_COLUMNS.values())
        violating = sum(number(r["robot_approach_violations"]) > 0 for r in group)
        safe = sum(served_safely(r) for r in group) / len(group)
        lines.append(f"| `{method}` | {len(group)} | {_pct(safe)} | "
                     f"{_pct(_rate(group, 'bite_delivered'))} | "
                     f"{_seconds(_nan_stat(np.median, delay))} | "
                     f"{_pct(_rate(group, 'within_limits'))} | {violating} | {causes} |")
        contacts = [f"  - {row['scene']}: {contact}" for row in group if row["contacts"]
                    for contact in row["contacts"].split("; ")]
        if contacts:
            listed += [f"- `{method}`, {len(contacts)} contacts:", *contacts[:LISTED_CONTACTS]]
            if len(contacts) > LISTED_CONTACTS:
                listed.append(f"  - and {len(contacts) - LISTED_CONTACTS} more (results.csv)")
    return [*lines, "", "Contacts (time, pair, region, cause: relative speed, estimated "
            "transient force against the region's limit):", "", *(listed or ["- none"]), ""]


def _readings(summary: dict[str, dict[str, float]], arm: str) -> list[str]:
    """What follows from the table: the method for each need, ours against the peer (`arm`
    names the robot)."""
    lines = []
    needs = [(key, higher, need.format(arm=arm), unit) for key, higher, need, unit in NEEDS]
    for key, higher, need, unit in needs:
        values = {m: s[key] for m, s in summary.items() if not math.isnan(s[key])}
        if not values:
            continue
        top = (max if higher else min)(values.values())
        if higher and top == 0:
            lines.append(f"- To {need}: no method does, in any scene.")
            continue
        chosen = ", ".join(f"`{m}`" for m, v in values.items() if v == top)
        lines.append(f"- To {need}: {chosen} ({_value(top, unit)}).")
    peer = summary.get(PEER)
    ours = {m: s for m, s in summary.items() if not m.startswith(PEER) and m != BASELINE}
    if peer is None or not ours:
        return lines
    for key, higher, need, unit in needs:
        if math.isnan(peer[key]):
            continue
        better = [f"`{m}`" for m, s in ours.items()
                  if (s[key] > peer[key] if higher else s[key] < peer[key])]
        worse = [f"`{m}`" for m, s in ours.items()
                 if (s[key] < peer[key] if higher else s[key] > peer[key])]
        lines.append(f"- Against `{PEER}` ({_value(peer[key], unit)}) on \"{need}\": ours beat it "
                     f"with {', '.join(better) or 'none'}; it wins over "
                     f"{', '.join(worse) or 'none'}.")
    return lines


def write_report(rows: Sequence[dict], out: Path, arm: str = "lwa4") -> Path:
    """out/campaign.md and out/figures/*.png from the table rows of a campaign of the robot
    named `arm`."""
    out = Path(out)
    summary = method_summary(rows)
    _figures(rows, out / "figures")
    _fault_figure(rows, out / "figures")
    scenes = len({row["scene"] for row in rows})
    text = "\n".join([
        "# Campaign",
        "",
        f"The arm: `{arm}`. {scenes} scenes, {len(rows)} runs (`results.csv`, one row per "
        "scene and method). "
        f"Success: status ok, no penetration of a capsule, max task error below "
        f"{1e3 * TASK_ERROR_SUCCESS_M:g} mm. Success within limits: clearance at least d_s − "
        f"{1e3 * CLEARANCE_TOLERANCE_M:g} mm, no joint beyond its URDF speed by 1 % or its range "
        "by 0.01 rad, no torque beyond its effort, the tip within "
        f"{1e3 * TASK_ERROR_SUCCESS_M:g} mm of the path curve and arrived before the run ended "
        "(rows written before those metrics existed keep the definition they were written "
        "with: no joint speed or effort beyond the URDF's). Delay: arrival against the "
        "nominal schedule, of the runs that arrived. Distances are exact capsule distances; "
        "tick = simulation wall time / control steps (plant integration included).",
        "",
        *_path_sections(rows, summary, arm),
        *fault_section(rows),
        *[f"![{name}](figures/{name})" for name in FIGURES],
        "",
        "A row is rerun alone with `lwa4-sim run scenes/SCENE.yaml --set KEY=VALUE ...` and "
        "the method's overrides (`lwa4_drake/studies/campaign/methods.py`).",
        "",
    ])
    path = out / "campaign.md"
    write_text_atomically(path, text)
    return path


def _path_sections(rows: Sequence[dict], summary: dict[str, dict[str, float]], arm: str
                   ) -> list[str]:
    """The table and readings by path and clearance; with a person, after the meal, which is
    what a serving campaign is judged by."""
    path = [summary_table(summary), *_readings(summary, arm), "", *failure_kinds(rows)]
    meal = meal_section(rows)
    if not meal:
        return path
    return [*meal, "## Path and clearance", "",
            "The obstacle campaigns' measures, for comparison only: a meal is not judged by "
            "them. Waiting, slowing and backing off leave the schedule (the task error grows "
            "while the spoon waits), and a clearance lost to a person who moves into the arm "
            "counts against \"success within limits\" here, though the contact list above "
            "judges who closed in.", "", *path]


def fault_section(rows: Sequence[dict]) -> list[str]:
    """With fault levels ("PRESET@LEVEL", campaign/faults.py), per preset and level,
    all judged on the truth: runs closer than d_s − CLEARANCE_TOLERANCE_M, runs in contact,
    success within limits, the median delay (of the runs that arrived) and task error; with a person, the share of the
    samples within the activation distance where the arm moved towards a part inside d_s."""
    leveled = [row for row in rows if split_method(row["method"])[1] is not None]
    if not leveled:
        return []
    lines = ["## Faults (judged on the truth)", "",
             f"Clearance violation: a run closer than d_s − {1e3 * CLEARANCE_TOLERANCE_M:g} mm "
             "to an obstacle or a body part. Contact: a capsule penetrated. Levels: "
             "`lwa4_drake/studies/campaign/faults.py`. The least true margin is the least "
             "d − d_s over the level's runs: a level's violations vanish once the filter "
             f"holds that much more, less {1e3 * CLEARANCE_TOLERANCE_M:g} mm (the robot margin "
             "Z_r, `safety.robot_margin`, or the tracker's `perception.margin_sigmas`).", "",
             "| preset | level | runs | clearance violations | least true margin (mm) | "
             "contacts | success within limits | median delay (s) | median max task error "
             "(mm) | d_s rule kept |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for method, group in _by_method(leveled).items():
        preset, level = split_method(method)
        violated = sum(number(r["min_clearance_margin_m"]) < -CLEARANCE_TOLERANCE_M
                       for r in group)
        near = np.nansum(_column(group, "samples_within_activation"))
        broken = np.nansum(_column(group, "clearance_rule_violations"))
        kept = f"{100 * (1 - broken / near):.2f} %" if near > 0 else "n/a"
        lines.append(
            f"| `{preset}` | `{level}` | {len(group)} | {violated} ({_pct(violated / len(group))})"
            f" | {_mm(_nan_stat(np.nanmin, _column(group, 'min_clearance_margin_m')))}"
            f" | {_pct(_rate(group, 'collided'))} | "
            f"{_pct(_rate(group, 'success_within_limits'))} | "
            f"{_seconds(_nan_stat(np.nanmedian, _column(group, 'delay_s')))} | "
            f"{_mm(_nan_stat(np.nanmedian, _column(group, 'max_task_error_m')))} | {kept} |")
    levels = {split_method(r["method"])[1] for r in leveled}
    swept = any(len(levels & set(sweep)) > 1 for sweep in SWEEPS.values())  # as drawn
    return [*lines, "", *[f"![{name}](figures/{name})" for name in FAULT_FIGURES if swept], ""]


def _fault_figure(rows: Sequence[dict], folder: Path) -> None:
    """Against latency and against noise, per preset (the sweeps' levels that ran): the share
    of runs with a clearance violation, and the least true margin over the runs, d − d_s."""
    from lwa4_drake.results.figures import plt

    groups = _by_method([r for r in rows if split_method(r["method"])[1] is not None])
    presets = list(dict.fromkeys(split_method(m)[0] for m in groups))
    fig, axes = plt.subplots(2, len(SWEEPS), figsize=(9, 6), sharex="col", sharey="row")
    drawn = False
    for column, (axis, levels) in enumerate(SWEEPS.items()):
        for preset in presets:
            swept = [(x, groups[f"{preset}@{level}"]) for level, x in levels.items()
                     if f"{preset}@{level}" in groups]
            if len(swept) < 2:
                continue
            margins = [(x, np.array([number(r["min_clearance_margin_m"]) for r in group]))
                       for x, group in swept]
            axes[0, column].plot([x for x, _ in margins],
                                 [np.mean(m < -CLEARANCE_TOLERANCE_M) for _, m in margins],
                                 marker="o", label=preset)
            axes[1, column].plot([x for x, _ in margins],
                                 [1e3 * np.nanmin(m) for _, m in margins], marker="o")
            drawn = True
        axes[0, column].set(title=f"against {axis.split()[0]}")
        axes[1, column].set(xlabel=axis)
        for ax in axes[:, column]:
            ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("runs with a clearance violation")
    axes[1, 0].set_ylabel("least true d − d_s over the runs (mm)")
    for ax in axes[1]:
        ax.axhline(-1e3 * CLEARANCE_TOLERANCE_M, color="0.4", lw=0.8, ls="--")
    if drawn:
        axes[0, 0].legend(fontsize=7)
        from lwa4_drake.results.figures import _save

        _save(fig, folder / FAULT_FIGURES[0])
    else:
        plt.close(fig)


def _styles(methods: Sequence[str]) -> dict[str, dict]:
    """One colour per method family, dashed with the safety filter (14 presets, 20 colours)."""
    from lwa4_drake.results.figures import plt

    bases = list(dict.fromkeys(m.removesuffix("+safety") for m in methods))
    colours = plt.get_cmap("tab10" if len(bases) <= 10 else "tab20").colors
    return {m: {"color": colours[bases.index(m.removesuffix("+safety")) % len(colours)],
                "linestyle": "--" if m.endswith("+safety") else "-"} for m in methods}


def _figures(rows: Sequence[dict], folder: Path) -> None:
    from lwa4_drake.results.figures import plt

    groups = _by_method(rows)
    style = _styles(list(groups))
    fig, ax = plt.subplots(figsize=(7, 4))
    for method, group in groups.items():
        d = np.sort(_column(group, "min_capsule_distance_m"))
        d = d[np.isfinite(d)]
        if d.size:
            ax.step(1e3 * d, np.arange(1, d.size + 1) / len(group), where="post", label=method,
                    **style[method])
    ax.axvline(0, color="k", lw=0.8)
    _finish(fig, ax, folder / FIGURES[0], xlabel="min capsule distance (mm)",
            ylabel="fraction of scenes", title="CDF of the min distance")

    fig, ax = plt.subplots(figsize=(7, 4))
    for method, group in groups.items():
        counts = np.nan_to_num(_column(group, "obstacles")).astype(int)
        ok = np.array([row["success"] == "true" for row in group])
        present = sorted(set(counts) - {0})
        ax.plot(present, [ok[counts == k].mean() for k in present], marker="o", label=method,
                **style[method])
    _finish(fig, ax, folder / FIGURES[1], xlabel="obstacles in the scene",
            ylabel="success rate", ylim=(-0.05, 1.05),
            title="Success against the number of obstacles")

    fig, ax = plt.subplots(figsize=(7, 4))
    for method, group in groups.items():
        ax.scatter(1e3 * _column(group, "min_capsule_distance_m"),
                   1e3 * _column(group, "max_task_error_m"), s=10, label=method,
                   color=style[method]["color"],
                   marker="x" if method.endswith("+safety") else "o")
    _finish(fig, ax, folder / FIGURES[2], xlabel="min capsule distance (mm)",
            ylabel="max task error (mm)", yscale="log", title="Task error against min distance")


def _finish(fig, ax, path: Path, **labels) -> None:
    from lwa4_drake.results.figures import _save

    ax.set(**labels)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    _save(fig, path)
