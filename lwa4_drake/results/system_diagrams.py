"""`lwa4-sim diagram`: each shipped scenario's system diagram as Graphviz .dot and .svg.

Drake names the Graphviz nodes after system ids, which depend on how many
systems the process made before, and lists the edges in an order that can vary
between processes; ids are renumbered in order of appearance and each run of
edges is sorted, so the files depend on the code alone and a test can compare
them with the committed ones.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

from lwa4_drake.common.atomic import write_atomically, write_text_atomically
from lwa4_drake.simulation.diagram import build_diagram
from lwa4_drake.simulation.scenario import load_scenario, shipped_scenarios

_SYSTEM_ID = re.compile(r"(?<![A-Za-z0-9])(_|cluster|s)(\d+)")


def normalized_dot(dot: str) -> str:
    """Renumber Drake's system ids 0, 1, 2, ... by first appearance."""
    numbers: dict[str, str] = {}

    def renumber(match: re.Match) -> str:
        return match.group(1) + numbers.setdefault(match.group(2), str(len(numbers)))

    lines = _SYSTEM_ID.sub(renumber, dot).split("\n")
    out: list[str] = []
    edges: list[str] = []
    for line in lines:
        if " -> " in line:
            edges.append(line)
            continue
        out += sorted(edges) + [line]
        edges = []
    return "\n".join(out + sorted(edges))


#: Diagrams beside the shipped scenarios': file name -> (scenario, --set overrides).
VARIANTS = {"benchmark_with_safety_filter": ("benchmark", ("safety.enabled=true",)),
            "benchmark_compiled": ("benchmark", ("control.runtime=compiled",))}


def diagram_sources() -> dict[str, tuple[str, tuple[str, ...]]]:
    """Every diagram `lwa4-sim diagram` draws: each shipped scenario, then the VARIANTS."""
    return {name: (name, ()) for name in sorted(shipped_scenarios())} | VARIANTS


def scenario_dot(name: str, overrides: tuple[str, ...] = ()) -> str:
    """The diagram of the blocks runtime, the design's (unless `overrides` set another)."""
    diagram, _ = build_diagram(load_scenario(name, ["control.runtime=blocks", *overrides]))
    return normalized_dot(diagram.GetGraphvizString(max_depth=1))


def write_diagrams(out: Path) -> list[Path]:
    """Write NAME.dot (and NAME.svg, where Graphviz's dot is installed) per diagram."""
    out = Path(out)
    dot_program = shutil.which("dot")
    written = []
    for name, (scenario, overrides) in diagram_sources().items():
        dot = scenario_dot(scenario, overrides)
        write_text_atomically(out / f"{name}.dot", dot)
        written.append(out / f"{name}.dot")
        if dot_program:
            svg = subprocess.run([dot_program, "-Tsvg"], input=dot.encode(), check=True,
                                 capture_output=True).stdout
            write_atomically(out / f"{name}.svg", lambda tmp, svg=svg: tmp.write_bytes(svg))
            written.append(out / f"{name}.svg")
    return written
