"""`lwa4-sim reproduce`: every experiment of Section 6, its figures, and REPORT.md.

The report takes the paper's claims one by one (claims.py), states what this
implementation measured and whether the claim holds; where it does not, it
says why (report.py).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from lwa4_drake.studies.experiments import run_jobs
from lwa4_drake.studies.reproduction.claims import (
    Claim,
    Results,
    claims_benchmark,
    claims_drawbacks,
    claims_escape_sweep,
    claims_speed_sweep,
    claims_two_obstacles,
)
from lwa4_drake.studies.reproduction.jobs import reproduction_jobs
from lwa4_drake.studies.reproduction.report import draw_figures, write_report


def reproduce(out: Path, workers: int | None = None,
              on_done: Callable[[dict, int, int], None] | None = None,
              force: bool = False) -> tuple[Path, list[Claim]]:
    start = time.perf_counter()
    out = Path(out)
    batch = run_jobs(reproduction_jobs(), out, workers, out / "summary.csv", on_done, force)
    results = Results(out, batch)
    claims = (claims_two_obstacles(results) + claims_benchmark(results)
              + claims_escape_sweep(results) + claims_speed_sweep(results)
              + claims_drawbacks(results))
    drawn = draw_figures(results)
    wall = time.perf_counter() - start
    claims.append(Claim("—", "the whole reproduction runs in under 10 minutes (2 cores)",
                        f"{wall:.0f} s", wall < 600))
    write_report(results, claims, drawn, wall, out / "REPORT.md")
    return out / "REPORT.md", claims
