"""Sphinx configuration of the course's static site (built by ``make docs``).

Why Sphinx with myst-nb: it executes every notebook with nbclient at build time (so
figures and printed results are on the page although the committed notebooks are
stripped), stops on any cell error (``nb_execution_raise_on_error``) and, with
``sphinx-build -W``, on any warning; it reads the README's Markdown as MyST, and it
installs from PyPI alone (Jupyter Book 2 needs Node.js; mkdocs-jupyter does not fail
on cell errors by default). The source tree is staged by docs/build_site.py.
"""

project = "mqteach"
author = "the mqteach authors"
copyright = "the mqteach authors, MIT licence"
extensions = ["myst_nb"]
html_theme = "furo"
html_title = "mqteach: multi-objective Q-learning for robot pathfinding"
exclude_patterns = ["_build", "**.ipynb_checkpoints", "jupyter_execute"]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3

# Execute every notebook on every build; a failing cell fails the build.
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_execution_timeout = 900
nb_execution_allow_errors = False
# A widget offers a PNG of its current state and a note beside its live view
# (mqteach.widgets); a static page shows those, not a dead widget placeholder.
nb_mime_priority_overrides = [
    ("html", "application/vnd.jupyter.widget-view+json", None),
    ("html", "application/vnd.jupyter.widget-state+json", None),
]
suppress_warnings = ["mystnb.unknown_mime_type"]
