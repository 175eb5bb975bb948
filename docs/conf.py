"""Sphinx configuration of the lwa4_drake documentation (docs/; built by
`sphinx-build -W --keep-going -b html docs docs/_build/html`)."""

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))

project = "lwa4_drake"
author = "lwa4_drake contributors"
copyright = "lwa4_drake contributors, BSD-3-Clause"

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinxarg.ext",
    "scenario_reference",
]

# The committed campaign folders are included by the results pages, not pages of their own.
exclude_patterns = ["_build", "**/.ipynb_checkpoints", "campaign*/**.md"]

# MyST: heading anchors make [text](page.md#a-heading) links checked at build time.
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

# The notebooks are rendered as committed: never executed at build time.
nb_execution_mode = "off"

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": True}

html_theme = "furo"
html_title = "lwa4_drake"
html_static_path: list[str] = []
# The pages name command-line options (--out) and quotes as written.
smartquotes = False
