"""Sphinx configuration of the reading edition (``make book``).

The site is built from the repository root (``sphinx-build -c docs/book . _build/book``) so the
committed notebooks are read where they are, with their outputs, and never executed. Maths is
rendered by a MathJax copy shipped in a Python package (``jupyter-server-mathjax``) and served
from the site itself: the pages read correctly with no network.
"""

from __future__ import annotations

import os
from pathlib import Path

import jupyter_server_mathjax

import mocaplib

project = "mocaplib: segmenting human motion capture"
author = "The mocaplib replication authors"
release = mocaplib.__version__
version = release

root_doc = "docs/book/index"
include_patterns = ["docs/book/*.md", "notebooks/*.ipynb"]
exclude_patterns = ["_build", ".venv", "**/.ipynb_checkpoints"]

extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax", "sphinx.ext.viewcode"]

# Notebooks are shown as committed: never executed while the site is built.
nb_execution_mode = "off"
nb_merge_streams = True
myst_enable_extensions = ["dollarmath", "amsmath"]

# numpydoc-style docstrings
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_member_order = "bysource"
autodoc_typehints = "description"

# MathJax 2 from the jupyter-server-mathjax package, copied into the site (no CDN).
_MATHJAX = Path(os.path.dirname(jupyter_server_mathjax.__file__)) / "static"
html_static_path = [str(_MATHJAX)]
mathjax_path = "MathJax.js?config=TeX-AMS-MML_HTMLorMML-full"
mathjax2_config = {
    "tex2jax": {
        "inlineMath": [["\\(", "\\)"]],
        "displayMath": [["\\[", "\\]"]],
        "processRefs": False,
        "processEnvironments": False,
        # myst-nb marks the page tex2jax_ignore and the maths itself class "math"
        "processClass": "math|output_area|tex2jax_process|mathjax_process",
    }
}

html_theme = "furo"
html_title = f"mocaplib {release}"
html_copy_source = False
html_show_sourcelink = False


def _alt_text(app, doctree, docname):
    """Give every figure from a notebook output an alt text: the title of its section."""
    from docutils import nodes

    for image in doctree.findall(nodes.image):
        alt = image.get("alt", "")
        if alt and not alt.endswith((".png", ".gif", ".jpg", ".svg")) and "/" not in alt:
            continue
        section = image.parent
        while section is not None and not isinstance(section, nodes.section):
            section = section.parent
        title = section.next_node(nodes.title).astext() if section is not None else docname
        image["alt"] = f"Figure: {title}"


def setup(app):
    app.connect("doctree-resolved", _alt_text)
