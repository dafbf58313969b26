"""Sphinx configuration of g1cc's documentation site: the API from the docstrings (autodoc,
napoleon) and the Markdown pages of docs/ (MyST). `make docs` builds it into docs/site/_build;
tests/test_docs.py builds it with warnings as errors."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

project = "g1cc"
author = "the g1cc authors"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "myst_parser"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False}
exclude_patterns = ["_build"]
html_theme = "alabaster"

