"""The notebooks execute top to bottom (shortened) and are committed without outputs."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
SHORT = {"01_build_the_diagram.ipynb": ("DURATION = 6.0", "DURATION = 1.0"),
         "02_compare_objectives.ipynb": ("DURATION = 10.0", "DURATION = 0.5"),
         "03_seated_person.ipynb": ("DURATION = 12.0", "DURATION = 1.0")}


@pytest.mark.parametrize("name", sorted(SHORT))
def test_notebook_is_committed_clean(name):
    notebook = nbformat.read(NOTEBOOKS / name, as_version=4)
    for cell in notebook.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None


#: Notebook 01 once more with its one line that switches arms set to the Kinova Gen3.
GEN3 = ('SCENE = "benchmark"', 'SCENE = "gen3_benchmark"')


@pytest.mark.parametrize("name, switches", [*((name, ()) for name in sorted(SHORT)),
                                            ("01_build_the_diagram.ipynb", GEN3)])
def test_notebook_executes(name, switches, tmp_path):
    notebook = nbformat.read(NOTEBOOKS / name, as_version=4)
    (parameters,) = [c for c in notebook.cells
                     if c.cell_type == "code" and SHORT[name][0] in c.source]
    for old, new in (SHORT[name], *([switches] if switches else [])):
        assert old in parameters.source
        parameters.source = parameters.source.replace(old, new)
    NotebookClient(notebook, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [o for c in notebook.cells if c.cell_type == "code" for o in c.outputs
              if o.output_type == "error"]
    assert not errors
