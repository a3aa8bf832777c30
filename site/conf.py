"""Sphinx configuration of the course website (built by ``python site/build.py``).

The pages are the stored executed notebooks, rendered as they are (never executed again), the
README's course table and equation table, environment.md and the API reference generated from
the docstrings. Everything a page loads (theme, MathJax, the widget manager) is served from the
site itself, so it reads with no network.
"""

from pathlib import Path

from docutils import nodes
from sphinx.application import Sphinx

project = "lexsdp-teach"
author = "lexsdp-teach"
copyright = "lexsdp-teach contributors"  # noqa: A001 (Sphinx's name)

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
]

root_doc = "index"
# README.md is a source of included sections, not a page of its own.
exclude_patterns = ["_build", "**.ipynb_checkpoints", "README.md"]
# Absolute: autosummary looks for its templates from the source folder, not from here.
templates_path = [str(Path(__file__).resolve().parent / "_templates")]

# The notebooks are stored executed; the site shows those outputs.
nb_execution_mode = "off"
nb_merge_streams = True
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3

autosummary_generate = True
autodoc_default_options = {"show-inheritance": True}
# Type fields such as "ndarray, shape (n,)" would link every word; one shape letter is no name.
suppress_warnings = ["ref.python"]
autodoc_typehints = "description"
autodoc_member_order = "bysource"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False

# Local copies of MathJax and of the widget manager (site/build.py fetches them from npm);
# the default CDN addresses do not load in a lab or on a train.
html_static_path = ["static", "_build/static"]
html_js_files = [("widget_label_typeset.js", {"priority": 100})]
mathjax_path = "mathjax/tex-chtml-full.js"
nb_ipywidgets_js = {"html-manager/embed.js": {}}

html_theme = "sphinx_book_theme"
html_title = "Hierarchical task control"
html_theme_options = {
    "show_toc_level": 2,
    "use_download_button": True,
    "home_page_in_toc": True,
}
html_last_updated_fmt = None
html_copy_source = True


def _display_math_as_in_jupyter(app: Sphinx, doctree: nodes.document) -> None:
    r"""Render a notebook's ``$$ ... $$`` as one display, as JupyterLab does.

    Sphinx puts display math that holds a line break (``\\`` in a matrix) in a ``split``
    environment, where the ``\tag{N}`` the notebooks number equations with is an error.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The running Sphinx application.
    doctree : docutils.nodes.document
        The document just read.
    """
    if not app.env.docname.startswith("notebooks/"):
        return
    for node in doctree.findall(nodes.math_block):
        if not node.get("nowrap"):
            node.children = [nodes.Text(rf"\[{node.astext()}\]")]
            node["nowrap"] = True


def setup(app: Sphinx) -> None:
    r"""Register the site's one transform.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The running Sphinx application.
    """
    app.connect("doctree-read", _display_math_as_in_jupyter)
