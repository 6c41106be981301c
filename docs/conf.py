"""Sphinx configuration of the hytrack manual (scripts/docs.sh builds it into build/docs/html)."""

import os
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
BUILD = pathlib.Path(os.environ.get("HYTRACK_BUILD_DIR", ROOT / "build")).resolve()
sys.path.insert(0, str(BUILD / "python"))  # the hytrack module, for the Python API page

project = "hytrack"
author = "the hytrack developers"
release = re.search(r"project\(hytrack VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text()).group(1)
version = release

extensions = ["myst_parser", "breathe", "sphinx.ext.autodoc", "sphinx.ext.mathjax"]
source_suffix = {".md": "markdown"}
exclude_patterns = ["_build", "run_examples.py", "figures/*.gp"]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
myst_dmath_double_inline = True
# MathJax 2 (Debian's) renders the \( \) and \[ \] that MyST writes; MyST's MathJax 3 classes
# would hide them from it.
myst_update_mathjax = False

breathe_projects = {"hytrack": str(BUILD / "docs" / "doxygen" / "xml")}
breathe_default_project = "hytrack"
breathe_default_members = ("members",)
cpp_index_common_prefix = ["hytrack::"]
# The API page renders the classes a user links against. A signature's other types (Eigen's,
# the standard library's, hytrack's internal ones) and the Doxygen anchors of entities the page
# does not render stay plain text; every other cross-reference must resolve (sphinx -n).
nitpick_ignore_regex = [
    ("cpp:identifier", r".*"),
    ("std:ref", r"(class|struct|namespace).*|.*_8h(_1.*)?"),
    ("py:class", r"function"),
    # pybind11's signatures of NumPy arguments: numpy.ndarray[numpy.float64[m, n]].
    ("py:class", r"numpy\.(ndarray|float64)|[mn1]"),
]

autodoc_default_options = {"members": True}

html_theme = "sphinx_rtd_theme"
html_theme_options = {"navigation_depth": 3, "collapse_navigation": False}
html_static_path = ["_static"]
html_css_files = ["hytrack.css"]
html_title = "hytrack manual"
# MathJax from Debian's libjs-mathjax, linked into _static by scripts/docs.sh (no network needed).
mathjax_path = "mathjax/MathJax.js?config=TeX-AMS_CHTML"
html_show_sourcelink = False
