"""REPORT.md and its figures, drawn from the saved runs of a reproduction folder."""

from __future__ import annotations

import html
from collections.abc import Callable
from pathlib import Path

from lwa4_drake.common.atomic import write_text_atomically
from lwa4_drake.common.names import slug
from lwa4_drake.results import figures
from lwa4_drake.results.metrics import TRACKING_TOLERANCE_M
from lwa4_drake.simulation.scenario import SafetySpec
from lwa4_drake.studies.reproduction.claims import Claim, Results, sweep_rows
from lwa4_drake.studies.reproduction.jobs import (
    BENCHMARK_ABLATIONS,
    TWO_OBSTACLE_DECAYS,
    TWO_OBSTACLE_MODELS,
    TWO_OBSTACLE_OBJECTIVES,
    reproduction_jobs,
    two_obstacle_folder,
)
from lwa4_drake.studies.reproduction.safety import safety_section


def draw_figures(r: Results) -> dict[str, Path]:
    """The report's figures (only those whose runs finished)."""
    out, drawn = r.out, {}

    def draw(name: str, make: Callable[[], Path]) -> None:
        try:
            drawn[name] = make()
        except (TypeError, ValueError, KeyError, AttributeError, IndexError):
            pass  # a figure whose runs are missing is left out; the claims say why

    for decay in TWO_OBSTACLE_DECAYS:
        runs = {f"{model}, {objective}": r.series(two_obstacle_folder(decay, model, objective))
                for model in TWO_OBSTACLE_MODELS for objective in TWO_OBSTACLE_OBJECTIVES}
        if all(s is not None for s in runs.values()):
            draw(f"Figs 9-10, λ = {decay} m", lambda runs=runs, decay=decay:
                 figures.link_two_comparison(runs, out / f"fig09_10_lambda_{decay}.png"))
    bench = r.series("benchmark")
    if bench is not None:
        for name, make in (("Fig. 11", figures.tip_path), ("Fig. 12", figures.tracking_error),
                           ("Fig. 13", figures.joint_velocities),
                           ("Fig. 15", figures.null_space_error),
                           ("benchmark distances", figures.distances)):
            draw(name, lambda make=make, name=name: make(bench, out / f"{slug(name)}.png"))
    ablations = {"paper settings": bench} | {
        label: r.series(folder) for folder, (label, _) in BENCHMARK_ABLATIONS.items()}
    if all(s is not None for s in ablations.values()):
        draw("Fig. 12, ablation", lambda: figures.tracking_error_ablation(
            ablations, TRACKING_TOLERANCE_M, out / "fig12_ablation.png"))
    for key, fig, drawer in (
            ("escape", "Fig. 16", figures.escape_sweep),
            ("escape_line", "Fig. 16, line model",
             lambda members, path: figures.escape_sweep(members, path, "line model")),
            ("speed", "Fig. 17", figures.speed_sweep)):
        members = [(v, s) for v, f in sweep_rows(r, key) if (s := r.series(f)) is not None]
        if members:
            draw(fig, lambda drawer=drawer, members=members, fig=fig:
                 drawer(members, out / f"{slug(fig)}.png"))
    for name, folders in (("drawback 1 (Figs 4-5)", ("in_plane", "off_plane")),
                          ("drawback 2 (Fig. 6)", ("line", "capsule"))):
        base = "drawback_perpendicular" if "1" in name else "drawback_extension"
        runs = {f: r.series(f"{base}/{f}") for f in folders}
        if all(s is not None for s in runs.values()):
            draw(name, lambda runs=runs, name=name:
                 figures.link_two_comparison(runs, out / f"{slug(name)}.png"))
    return drawn


def markdown_cell(text: str) -> str:
    """Text for a Markdown table cell: HTML-escaped (it may come from a scenario file)."""
    return html.escape(text, quote=False).replace("|", "\\|")


def write_report(r: Results, claims: list[Claim], drawn: dict[str, Path], wall: float,
                 path: Path) -> None:
    esc = markdown_cell
    failed = sorted(f for f, status in r.status.items() if status == "error")
    lines = [
        "# lwa4_drake: reproduction of Section 6",
        "",
        "Dede, Maaroof, Tatlicioglu, *A New Objective Function for Obstacle Avoidance by "
        "Redundant Service Robot Arms*. Each claim of the paper, what this implementation "
        "measured, and whether the claim holds. Produced by `lwa4-sim reproduce` in "
        f"{wall:.0f} s.",
        "",
        "| section | the paper | we measured | verdict |",
        "|---|---|---|---|",
    ]
    lines += [f"| {esc(c.section)} | {esc(c.paper)} | {esc(c.measured)} | {c.verdict} |"
              for c in claims]
    lines += ["", f"Runs: {len(r.status)}, failed: {len(failed)}"
              + (f" ({esc(', '.join(failed))}; see their error.txt)" if failed else "") + ".", ""]
    lines += ["## Where we differ from the paper, and why", "", *NOTES, ""]
    lines += safety_section(reproduction_jobs(), r.metrics, SafetySpec().clearance)
    lines += ["## Figures", ""]
    for name, figure in drawn.items():
        lines += [f"### {esc(name)}", "", f"![{esc(name)}]({figure.relative_to(r.out)})", ""]
    write_text_atomically(path, "\n".join(lines))


NOTES = [
    "- **Escape-velocity decay length λ.** Eq. (18) reads v_m exp(−d) with d in metres, "
    "i.e. λ = 1 m. At the 6.1 distances (72-78 mm) the two pairs' weights then differ by "
    "under 1 %, so the exponential method acts like the sum-of-distances objective that "
    "the paper itself faults (Fig. 3c): the obstacle with the longer lever arm (ob1, near "
    "the elbow) wins and link two is pushed onto ob2. With λ = 0.02 m the weights follow "
    "the distances closely and the exponential method balances do1 and do2 better than "
    "the reciprocal one, which is the paper's claim. Both are reported above.",
    "- **Line vs capsule.** The paper's 6.1 numbers (71.66/78.43 mm) are distances to the "
    "infinite line through link two; ob1's foot lies past the elbow (drawback 2), so the "
    "exact capsule gives 71.83 mm. For the paper's conclusion this changes nothing: under "
    "exact capsules the 6.1 comparison comes out as under the line model, for both λ (the "
    "6.1 rows). Exact geometry does move the escape sweep's band of near misses and its "
    "critical v_m (the two Fig. 16 row sets).",
    "- **v_m = 0.1 does not penetrate here.** With point obstacles and 40 mm links, the "
    "benchmark's −x path brings link two through the vertical, 60 mm from X_O whatever "
    "joint 1 does: 20 mm is the least distance our geometry allows. The paper's "
    "penetration would need an obstacle radius or a path it does not state; we do not "
    "bend the scenario to force it.",
    "- **Where the escape sweep is not monotone.** Well below the critical v_m, link two "
    "crosses the vertical about 60 mm from X_O and bottoms out at the 20 mm floor. Just "
    "below the critical value joint 1 has turned part of the way when link two arrives, too "
    "little to clear it: link two passes the obstacle later and tilted, where that floor "
    "does not hold, and comes closer, in some runs into the obstacle (see the Fig. 16 rows: "
    "both distance models show it, at different v_m). An escape that is started but not "
    "finished can be worse than none; the paper's coarser sweep would not show this band.",
    "- **Tracking error (peak and after 4 s).** Two terms couple the self-motion into the "
    "main task: the paper's law (13) leaves J θ̈_N = −J̇ P g (SPEC §3), and gravity-only N "
    "leaves the Coriolis torques uncompensated. The error is therefore largest during the "
    "sudden configuration change (the fastest self-motion) and, after the tip stops at "
    "3.3 s, decays as the arm settles towards the configuration where P g = 0. The "
    "ablation runs (see the Fig. 12 rows and the ablation figure) remove the terms one by "
    "one: full N keeps the first; full N with the strict law removes both, and the error "
    "drops by two orders of magnitude throughout. How fast the self-motion settles depends on the "
    "link inertias and the path, neither of which the paper publishes (ours: "
    "urdf/lwa4.urdf, scenarios/benchmark.yaml).",
    "- **Contact.** As in the paper, obstacles exert no force: a link passes through.",
]
