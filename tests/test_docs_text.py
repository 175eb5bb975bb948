"""The README is a front door: short, its commands what CI runs; the user documents name
concepts and pages, not issues or development sessions, which CHANGELOG.md keeps."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: Words of a log, not of a user document.
HISTORY = re.compile(r"\bissues? #?\d+|\bsessions?\b|\bstop \d+\b|\bSPEC §", re.IGNORECASE)
QUICK_START = {
    "1": 'python3 -m venv .venv && . .venv/bin/activate && pip install . && lwa4-sim reproduce',
    "2": 'python3 -m venv .venv && . .venv/bin/activate && pip install ".[test]" && pytest',
}


def quick_start() -> dict[str, str]:
    """The README's numbered quick-start commands: the line after each `# N.` comment."""
    lines = README.read_text(encoding="utf-8").splitlines()
    return {m.group(1): lines[i + 1] for i, line in enumerate(lines)
            if (m := re.match(r"# (\d)\. ", line))}


def user_documents() -> list[Path]:
    docs = [p for p in (ROOT / "docs").rglob("*.md") if "_build" not in p.parts]
    return [README, *docs, *(ROOT / "notebooks").glob("*.ipynb"),
            *(ROOT / "lwa4_drake" / "simulation" / "scenario").glob("*.py")]


def test_the_readme_is_short():
    assert len(README.read_text(encoding="utf-8").splitlines()) <= 250


def test_the_quick_start_commands_are_unchanged_and_ci_runs_the_test_and_docs_commands():
    commands = quick_start()
    assert {k: commands[k] for k in QUICK_START} == QUICK_START
    assert "sphinx-build -W --keep-going -b html docs docs/_build/html" in commands["3"]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert commands["2"] in ci and commands["3"] in ci
    assert ci.index(commands["3"]) < ci.index(commands["2"])  # the tests check the built site


@pytest.mark.parametrize("path", user_documents(), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_user_document_tells_the_history(path):
    found = [m.group(0) for m in HISTORY.finditer(path.read_text(encoding="utf-8"))]
    assert not found, f"{path.relative_to(ROOT)}: {found}; history goes to CHANGELOG.md"


def test_the_history_is_a_keep_a_changelog():
    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert "## [Unreleased]" in text
    for heading in ("### Added", "### Changed", "### Fixed"):
        assert heading in text
    assert not re.search(r"\bissues? #?\d+", text, re.IGNORECASE)  # by capability
