"""The house by concept (docs/guide/architecture.md): imports run down the layers, never in
a circle, and the package's top level holds only its face and the command line."""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "lwa4_drake"
#: Lowest first. A folder may import its own modules and any folder of a lower layer;
#: folders that share a layer are siblings and import neither each other nor anything above.
LAYERS = [
    {"common", "scenarios"},
    {"robot"},
    {"geometry"},
    {"control", "person", "perception"},
    {"simulation"},
    {"results"},
    {"studies", "hardware"},
    {"cli", "__init__"},
]
TOP_LEVEL_MODULES = {"__init__", "cli"}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" and len(parts) > 1 else parts)


def resolve(name: str, modules: set[str]) -> str | None:
    """The package module that `lwa4_drake.<name>` (or a name imported from it) is."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


@functools.cache
def import_graph() -> dict[str, set[str]]:
    """module -> the package modules it imports, at any depth of its code."""
    sources = {module_name(path): path for path in PACKAGE.rglob("*.py")}
    modules = set(sources)
    graph = {}
    for module, path in sources.items():
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [f"{node.module}.{alias.name}" for alias in node.names]
            elif isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            else:
                continue
            for name in names:
                if name.startswith("lwa4_drake."):
                    target = resolve(name.removeprefix("lwa4_drake."), modules)
                    if target is not None and target != module:
                        targets.add(target)
        graph[module] = targets
    return graph


def layer_of(module: str) -> int:
    folder = module.split(".")[0]
    return next(i for i, layer in enumerate(LAYERS) if folder in layer)


def cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import circle, if there is any (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for target in sorted(graph[node]):
            if state.get(target) == 1:
                return stack[stack.index(target):] + [target]
            if target not in state and (found := visit(target)):
                return found
        state[node] = 2
        stack.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_graph_is_read_from_the_sources():
    graph = import_graph()
    assert "simulation.diagram" in graph["simulation.simulate"]
    assert "common.errors" in graph["cli"]  # a function-level import counts as well
    assert all(module.split(".")[0] in set().union(*LAYERS) for module in graph)


def test_the_cycle_finder_finds_a_circle():
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_no_import_cycle():
    assert cycle(import_graph()) is None


@pytest.mark.parametrize("module", sorted(import_graph()))
def test_imports_run_down_the_layers(module):
    folder, layer = module.split(".")[0], layer_of(module)
    upward = [target for target in import_graph()[module]
              if target.split(".")[0] != folder and layer_of(target) >= layer]
    assert not upward, f"{module} imports {upward}: a sibling or a higher layer"


def test_top_level_holds_the_face_and_the_command_line():
    top = {path.stem for path in PACKAGE.glob("*.py")}
    assert top == TOP_LEVEL_MODULES
    folders = {path.parent.name for path in PACKAGE.glob("*/__init__.py")}
    assert folders == set().union(*LAYERS) - TOP_LEVEL_MODULES


def test_every_folder_says_what_lives_there():
    for init in PACKAGE.rglob("__init__.py"):
        if init.parent != PACKAGE:
            docstring = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8")))
            assert docstring, f"{init.relative_to(PACKAGE)} has no docstring"


def test_the_public_face_names_resolve():
    import lwa4_drake

    for name in lwa4_drake.__all__:
        assert getattr(lwa4_drake, name) is not None
    with pytest.raises(AttributeError):
        lwa4_drake.no_such_name  # noqa: B018


def test_importing_the_package_loads_nothing_heavy():
    import subprocess
    import sys

    code = "import sys, lwa4_drake; print(sorted(m for m in sys.modules if m.startswith(('pydrake', 'numba', 'lwa4_drake.'))))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_notebooks_use_the_public_face_only():
    import json

    notebooks = sorted((PACKAGE.parent / "notebooks").glob("*.ipynb"))
    assert notebooks
    for notebook in notebooks:
        for cell in json.loads(notebook.read_text(encoding="utf-8"))["cells"]:
            for node in ast.walk(ast.parse("".join(cell["source"]))) if cell["cell_type"] == "code" else ():
                if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("lwa4_drake"):
                    assert node.module == "lwa4_drake", f"{notebook.name}: from {node.module}"
