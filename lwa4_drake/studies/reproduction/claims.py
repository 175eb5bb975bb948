"""The paper's claims, one by one (SPEC §5): what was measured and whether the claim holds.

Nothing is claimed that was not measured: a claim whose runs failed is reported as not
measured.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lwa4_drake.results import figures
from lwa4_drake.results.metrics import SETTLING_TIME_S, TRACKING_TOLERANCE_M, format_mm
from lwa4_drake.results.run_folder import load_metrics, load_series
from lwa4_drake.simulation.timeseries import TimeSeries
from lwa4_drake.studies.experiments import SWEEPS, Batch

#: Margins of the 6.1 verdicts: the exponential run is "balanced" while |do1 − do2| stays
#: below BALANCED_MARGIN_M; the reciprocal run ends "much closer to ob2" when its do2 ends
#: below the exponential's and its final do1 − do2 is CLOSER_FACTOR times the exponential's.
BALANCED_MARGIN_M = 0.03
CLOSER_FACTOR = 1.5
#: Link two counts as "clear" of the obstacle in the escape sweep above this distance (m).
CLEAR_MARGIN_M = 0.03
@dataclass
class Claim:
    section: str
    paper: str
    measured: str
    holds: bool | None  # None: not measured or not a yes/no claim

    @property
    def verdict(self) -> str:
        return {True: "holds", False: "**does not hold**", None: "not measured"}[self.holds]
from lwa4_drake.studies.reproduction.jobs import (
    BENCHMARK_ABLATIONS,
    SWEEP_VARIANTS,
    TWO_OBSTACLE_DECAYS,
    TWO_OBSTACLE_MODELS,
    TWO_OBSTACLE_OBJECTIVES,
    two_obstacle_folder,
)


class Results:
    """Read access to a reproduction folder; a missing or failed run reads as None."""

    def __init__(self, out: Path, batch: Batch) -> None:
        self.out = out
        self.status = {row["folder"]: row["status"] for row in batch.ordered_rows()}

    def series(self, folder: str) -> TimeSeries | None:
        if self.status.get(folder, "error") == "error":
            return None
        return load_series(self.out / folder)

    def metrics(self, folder: str) -> dict | None:
        if self.status.get(folder, "error") == "error":
            return None
        return load_metrics(self.out / folder)


def link_two_pair(series: TimeSeries, key: str) -> np.ndarray:
    """Distance series of one pair, e.g. "link2/ob1"."""
    return series.distances[:, series.pair_keys.index(key)]


def balance_gap(series: TimeSeries) -> float:
    """max_t |do1 − do2| of link two (Section 6.1)."""
    gap = link_two_pair(series, "link2/ob1") - link_two_pair(series, "link2/ob2")
    return float(np.abs(gap).max())


def final_gap(series: TimeSeries) -> float:
    """do1 − do2 of link two at the end of the run."""
    gap = link_two_pair(series, "link2/ob1") - link_two_pair(series, "link2/ob2")
    return float(gap[-1])


def balanced_against(exp: TimeSeries, rec: TimeSeries) -> bool:
    """The 6.1 claim with the margins above."""
    return (balance_gap(exp) < BALANCED_MARGIN_M
            and link_two_pair(rec, "link2/ob2")[-1] < link_two_pair(exp, "link2/ob2")[-1]
            and final_gap(rec) > CLOSER_FACTOR * final_gap(exp) > 0)


def claims_two_obstacles(r: Results) -> list[Claim]:
    claims = []
    for model, expected in (("line", (71.66, 78.43)), ("capsule", (71.83, 78.43))):
        s = r.series(two_obstacle_folder("1", model, "exponential"))
        if s is None:
            claims.append(Claim("6.1", f"initial do1/do2 ({model})", "run failed", None))
            continue
        do1, do2 = 1e3 * link_two_pair(s, "link2/ob1")[0], 1e3 * link_two_pair(s, "link2/ob2")[0]
        holds = abs(do1 - expected[0]) <= 0.05 and abs(do2 - expected[1]) <= 0.05
        claims.append(Claim("6.1", f"initial do1/do2 = {expected[0]}/{expected[1]} mm ({model} "
                            "model)", f"{do1:.2f}/{do2:.2f} mm", holds))
    drift = []
    for name in TWO_OBSTACLE_DECAYS:
        for model in TWO_OBSTACLE_MODELS:
            for objective in TWO_OBSTACLE_OBJECTIVES:
                m = r.metrics(two_obstacle_folder(name, model, objective))
                if m is not None:
                    drift.append(m["max_tracking_error_m"])
    claims.append(Claim("6.1", "tip held at its initial position (pure self-motion)",
                        f"largest tip deviation over all 8 runs {format_mm(max(drift))}"
                        if drift else "runs failed",
                        (max(drift) < 1e-4) if drift else None))
    for name, (decay, v_m) in TWO_OBSTACLE_DECAYS.items():
        for model in TWO_OBSTACLE_MODELS:
            exp = r.series(two_obstacle_folder(name, model, "exponential"))
            rec = r.series(two_obstacle_folder(name, model, "reciprocal"))
            paper = (f"Figs 9-10 ({model} model, λ = {decay:g} m, v_m = {v_m:g}): exponential "
                     "keeps do1, do2 balanced; reciprocal ends with link two much closer to ob2")
            if exp is None or rec is None:
                claims.append(Claim("6.1", paper, "runs failed", None))
                continue
            e1, e2 = link_two_pair(exp, "link2/ob1")[-1], link_two_pair(exp, "link2/ob2")[-1]
            r1, r2 = link_two_pair(rec, "link2/ob1")[-1], link_two_pair(rec, "link2/ob2")[-1]
            measured = (f"exponential: max |do1 − do2| = {format_mm(balance_gap(exp))}, final do1/do2 "
                        f"= {format_mm(e1)}/{format_mm(e2)}; reciprocal: final do1/do2 = {format_mm(r1)}/{format_mm(r2)} "
                        f"(balanced: max |do1 − do2| < {format_mm(BALANCED_MARGIN_M)}; much closer: "
                        f"do2 below the exponential's and do1 − do2 ≥ {CLOSER_FACTOR}× its)")
            claims.append(Claim("6.1", paper, measured, balanced_against(exp, rec)))
    return claims


def _ablations(r: Results, key: str) -> list[str]:
    """One metric of each benchmark ablation run, formatted, e.g. "full N: 0.435 mm"."""
    return [f"{label}: {format_mm(m[key], 3)}" for folder, (label, _) in
            BENCHMARK_ABLATIONS.items() if (m := r.metrics(folder)) is not None]


def _settling(m: dict, s: TimeSeries) -> list[str]:
    """When the benchmark's error settles, and how fast the arm still moves at 4 s."""
    settle = m["tracking_settling_time_s"]
    speed = np.linalg.norm(s.qdot[np.searchsorted(s.t, SETTLING_TIME_S)])
    return [f"below 0.2 mm from t = {settle:.2f} s" if settle is not None
            else "never below 0.2 mm", f"joint speed |q̇| = {speed:.2f} rad/s at 4 s"]


def claims_benchmark(r: Results) -> list[Claim]:
    m, s = r.metrics("benchmark"), r.series("benchmark")
    if m is None or s is None:
        return [Claim("6.2", "benchmark", "run failed", None)]
    speed = np.linalg.norm(s.qdot, axis=1)
    fast = s.t[speed > 0.5 * speed.max()]
    k = s.pair_keys.index("link2/ob")
    u = s.directions[:, k, :2]
    angle = np.unwrap(np.arctan2(u[:, 1], u[:, 0]))
    after = m["max_tracking_error_after_4s_m"]
    return [
        Claim("6.2, Fig. 12", "tracking error < 0.2 mm after 4 s",
              "; ".join([format_mm(after), *_settling(m, s),
                         *_ablations(r, "max_tracking_error_after_4s_m")]),
              after < TRACKING_TOLERANCE_M),
        Claim("6.2, Fig. 12", "tracking error about 1 mm at most",
              "; ".join([format_mm(m["max_tracking_error_m"]),
                         *_ablations(r, "max_tracking_error_m")]),
              m["max_tracking_error_m"] < 2e-3),
        Claim("6.2, Figs 13-14", "sudden configuration change from ≈1 s to ≈1.8 s",
              f"joint speed above half its peak ({speed.max():.2f} rad/s) from "
              f"{fast.min():.2f} s to {fast.max():.2f} s", None),
        Claim("6.2, Fig. 14", "the obstacle is not penetrated; the arm goes around it",
              f"min capsule distance {format_mm(m['min_capsule_distance_m'])}; seen from above, the "
              f"direction from the obstacle to link two turns by "
              f"{np.degrees(angle.max() - angle.min()):.0f}°",
              m["min_capsule_distance_m"] > 0),
        Claim("6.2, Fig. 15", "|ė_N| stays bounded",
              f"max |ė_N| = {m['max_null_space_error']:.3f} rad/s, final "
              f"{np.linalg.norm(s.null_space_error[-1]):.3f} rad/s",
              bool(np.isfinite(m["max_null_space_error"]))),
    ]


def sweep_rows(r: Results, name: str) -> list[tuple[float, str]]:
    """(value, folder) of each member of the report's sweep `name` (SWEEP_VARIANTS)."""
    return [(job.value, f"sweep_{name}/{job.folder}")
            for job in SWEEPS[SWEEP_VARIANTS[name][0]].jobs()]


def claims_escape_sweep(r: Results) -> list[Claim]:
    return [claim for name in ("escape", "escape_line") for claim in _escape_claims(r, name)]


def _escape_claims(r: Results, name: str) -> list[Claim]:
    section = f"6.2, Fig. 16 ({SWEEP_VARIANTS[name][2]})"
    rows, collided = [], []
    for value, folder in sweep_rows(r, name):
        s = r.series(folder)
        if s is not None:
            d = figures.link_two_distance(s)
            rows.append((value, d.min(), s.t[d.argmin()]))
            if value > 0.1 and figures.link_two_distance(s, exact=True).min() < 0:
                collided.append(value)
    if len(rows) < 2:
        return [Claim(section, "escape sweep", "runs failed", None)]
    values, minima, times = (np.array(c) for c in zip(*rows, strict=True))
    slow = values < 5
    table = ", ".join(f"{v:g}: {format_mm(d)} at {t:.2f} s" for v, d, t in rows)
    if collided:
        table += ("; link two enters the obstacle (exact capsule) at v_m = "
                  + ", ".join(f"{v:g}" for v in collided))
    v01 = [d for v, d, _ in rows if v == 0.1]
    return [
        Claim(section, "min link-two distance does not decrease as v_m grows",
              table, bool(np.all(np.diff(minima) >= -5e-4))),
        Claim(section, "v_m < 5: link two almost collides at about t = 1 s",
              f"v_m < 5: min {format_mm(minima[slow].max())} or less, at t = "
              f"{times[slow].min():.2f}-{times[slow].max():.2f} s",
              bool(np.all(minima[slow] < CLEAR_MARGIN_M) and np.all(np.abs(times[slow] - 1) < 0.5))),
        Claim(section, "critical escape velocity 5 m/s",
              f"smallest swept v_m from which every larger one keeps link two "
              f"> {format_mm(CLEAR_MARGIN_M)} away: "
              + (f"{critical:g}" if (critical := _critical(values, minima)) is not None
                 else "none of the swept values"), None),
        Claim(section, "v_m = 0.1: link two passes through the obstacle",
              f"min link-two distance {format_mm(v01[0])}: no penetration. The −x path swings link "
              "two through the vertical, where its axis passes 60 mm from the obstacle "
              "whatever joint 1 does (drawback 1); 60 − 40 mm link radius = 20 mm is the "
              "floor a point obstacle can reach" if v01 else "run failed",
              bool(v01[0] < 0) if v01 else None),
        Claim(section, "v_m = 20 keeps link two clear",
              format_mm(minima[values == 20][0]) if (values == 20).any() else "run failed",
              bool(minima[values == 20][0] > CLEAR_MARGIN_M) if (values == 20).any() else None),
    ]


def _critical(values: np.ndarray, minima: np.ndarray) -> float | None:
    """The smallest swept v_m from which every larger one keeps link two clear (sorted
    values; None when the largest does not)."""
    unclear = np.flatnonzero(minima <= CLEAR_MARGIN_M)
    if unclear.size == 0:
        return float(values[0])
    return float(values[unclear[-1] + 1]) if unclear[-1] + 1 < values.size else None


def claims_speed_sweep(r: Results) -> list[Claim]:
    rows = []
    for value, folder in sweep_rows(r, "speed"):
        s = r.series(folder)
        if s is not None:
            rows.append((value, figures.link_two_distance(s).min()))
    if len(rows) < 2:
        return [Claim("6.2, Fig. 17", "speed sweep", "runs failed", None)]
    minima = np.array([d for _, d in rows])
    return [Claim("6.2, Fig. 17", "faster task, smaller distance to the obstacle (v_m = 5)",
                  ", ".join(f"{v:g} m/s: {format_mm(d)}" for v, d in rows),
                  bool(np.all(np.diff(minima) <= 5e-4)))]


def claims_drawbacks(r: Results) -> list[Claim]:
    claims = []
    inside, outside = (r.series(f"drawback_perpendicular/{f}") for f in ("in_plane", "off_plane"))
    if inside is not None and outside is not None:
        d_in, d_out = inside.capsule_distances[:, 0], outside.capsule_distances[:, 0]
        hit = inside.t[d_in < 0]
        claims.append(Claim(
            "5, Figs 4-5", "escape velocity perpendicular to what joint 1 can do: no reaction "
            "in joint 1, collision (at ≈12 s in the paper's case)",
            f"in-plane obstacle: joint 1 moves at most {np.abs(inside.q[:, 0]).max():.1e} rad, "
            + (f"link two enters the obstacle at t = {hit.min():.2f} s (min {format_mm(d_in.min())})"
               if hit.size else f"no contact (min {format_mm(d_in.min())})")
            + f"; 30 mm off the plane, joint 1 turns {np.degrees(np.abs(outside.q[:, 0]).max()):.1f}°"
            f" and the min distance is {format_mm(d_out.min())}",
            bool(hit.size and np.abs(inside.q[:, 0]).max() < 1e-6)))
    line, capsule = (r.series(f"drawback_extension/{f}") for f in ("line", "capsule"))
    if line is not None and capsule is not None:
        moved = [np.abs(s.q - s.q[0]).max() for s in (line, capsule)]
        claims.append(Claim(
            "5, Fig. 6", "obstacle near a link's extension: the line model reacts, though no "
            "collision is possible; exact geometry does not",
            f"line model: joints move up to {np.degrees(moved[0]):.1f}° (line distance "
            f"{format_mm(line.distances[0, 0])}); capsule: {np.degrees(moved[1]):.2g}° (capsule "
            f"distance {format_mm(capsule.distances[0, 0])})",
            bool(moved[0] > np.radians(1.0) and moved[1] < np.radians(0.01))))
    return claims or [Claim("5", "drawbacks", "runs failed", None)]
