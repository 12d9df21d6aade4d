"""Sphinx configuration of the project's documentation site (built by docs/build_site.py).

The source folder is a staging copy that docs/build_site.py assembles: docs/*.md, the notebooks of
examples/ (executed here by myst-nb), the API and CLI reference pages of docs/site/, and the
mission's video.
"""

from __future__ import annotations

import os

project = "quadrotor-fmi"
author = "the quadrotor-fmi authors"
html_title = "quadrotor-fmi"
extensions = [
    "myst_nb",  # Markdown pages and the notebooks, executed at build time
    "sphinx.ext.autodoc",  # the API reference from the docstrings
    "sphinx.ext.napoleon",  # ... which are numpydoc
    "sphinxarg.ext",  # the CLI reference from the argparse parser
]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "conf.py"]
suppress_warnings = ["myst.header", "myst.xref_missing", "misc.highlighting_failure"]

nb_execution_mode = "force"  # the notebooks are stored without outputs: run each one
nb_execution_timeout = int(os.environ.get("QUADFMU_SITE_TIMEOUT", "900"))
nb_execution_raise_on_error = True  # a failing notebook fails the build, with its traceback
nb_execution_in_temp = True  # their results folders stay out of the site
nb_merge_streams = True

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": False, "undoc-members": False}
napoleon_google_docstring = False
napoleon_numpy_docstring = True

html_theme = "furo"
html_static_path = ["_static"]
html_favicon = "favicon.svg"
