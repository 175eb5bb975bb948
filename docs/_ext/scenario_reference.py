"""Sphinx extension: the references generated from the code at build time.

reference/scenario.md holds the prose; this extension appends one table a section of the
schema, read by lwa4_drake.simulation.scenario.reference from the dataclasses (types,
defaults, the `#:` meanings) and from the range checks (bounds). reference/api.md gets an
autoclass for every LeafSystem of the package, guide/presets.md every preset's settings
(presets.py's PRESETS). Nothing is copied by hand.
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import TYPE_CHECKING

from lwa4_drake.simulation.scenario.presets import presets_markdown
from lwa4_drake.simulation.scenario.reference import KeyDoc, Section, scenario_reference

if TYPE_CHECKING:  # the tables are made without Sphinx too (tests/test_docs_reference.py)
    from sphinx.application import Sphinx

PAGE = "reference/scenario"
API_PAGE = "reference/api"
PRESETS_PAGE = "guide/presets"
PACKAGE = Path(__file__).resolve().parents[2] / "lwa4_drake"
COLUMNS = ("key", "type", "default", "bounds and requirements", "meaning")


def cell(text: str) -> str:
    """Text safe inside a Markdown table cell."""
    return text.replace("|", "\\|").replace("\n", " ")


def key_row(k: KeyDoc) -> str:
    bounds = "; ".join(f"{b.text} ({b.where})" for b in k.bounds) or "—"
    values = (f"`{k.key}`", k.type, f"`{k.default}`", bounds, k.meaning)
    return "| " + " | ".join(cell(v) for v in values) + " |"


def section_markdown(section: Section) -> str:
    title = f"`{section.key}:`" if section.key else "Top level"
    lines = [f"## {title}", "", section.title, ""]
    if section.summary:
        lines += [" ".join(section.summary.split()), ""]
    lines += ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += [key_row(k) for k in section.keys]
    return "\n".join(lines) + "\n"


def reference_markdown() -> str:
    """Every section's table, in the schema's order."""
    return "\n".join(section_markdown(s) for s in scenario_reference() if s.keys)


def leaf_systems() -> list[str]:
    """Every class of the package derived from LeafSystem, as module.Class, by module."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        module = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.ClassDef) and any(
                    isinstance(b, ast.Name) and b.id == "LeafSystem" for b in node.bases):
                found.append(f"{module}.{node.name}")
    return found


def blocks_markdown() -> str:
    directives = "\n".join(f".. autoclass:: {name}\n   :members:\n" for name in leaf_systems())
    return "```{eval-rst}\n" + directives + "```\n"


GENERATED = {PAGE: reference_markdown, API_PAGE: blocks_markdown,
             PRESETS_PAGE: presets_markdown}


def append_generated(app: Sphinx, docname: str, source: list[str]) -> None:
    if docname in GENERATED:
        source[0] += "\n" + GENERATED[docname]()


def always_outdated(app: Sphinx, env, added, changed, removed) -> list[str]:
    """The schema and the blocks live in the code: rebuild their pages on every build."""
    return list(GENERATED)


def plain_docstring(app: Sphinx, what: str, name: str, obj: object, options: object,
                    lines: list[str]) -> None:
    """The package's docstrings are plain text: |x| is a norm, not a substitution."""
    lines[:] = [line.replace("|", "\\|") for line in lines]


def setup(app: Sphinx) -> dict:
    app.connect("autodoc-process-docstring", plain_docstring)
    app.connect("source-read", append_generated)
    app.connect("env-get-outdated", always_outdated)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
