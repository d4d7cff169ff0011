"""Sphinx's configuration of the reports' book (tools/book.py builds it; docs/reports.md says what it is).

Offline by construction: the notebooks are the executed ones papermill wrote (myst-nb runs nothing), the
math is typeset by the reports' own MathJax 2 copy (``reports/mathjax/``, tools/copy_mathjax.py), the theme's
assets are bundled, and no page loads anything from another host (tests/test_book.py checks it).
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # book_slug

project = "Forward jump of a 4-link biped"
author = "the biped project"
copyright = "the biped project"

extensions = ["myst_nb"]

# -- the notebooks: the executed ones, never run again ------------------------------------------------
nb_execution_mode = "off"
nb_merge_streams = True
nb_output_stderr = "remove"
# the notebooks' Markdown outputs (their tables of results) parsed as MyST, as the Markdown cells are:
# CommonMark, myst-nb's default, has no tables and showed them as lines of "|"
nb_render_markdown_format = "myst"
# "hide-cell": the exercises' solutions folded away, a click away
nb_code_prompt_show = "Show {type}"
nb_code_prompt_hide = "Hide {type}"

myst_enable_extensions = ["dollarmath", "amsmath", "html_image"]
myst_dmath_double_inline = True


myst_heading_anchors = 3
myst_heading_slug_func = "book_slug.jupyter_slug"  # Jupyter's anchors (book/book_slug.py)

# -- the math: MathJax 2.7, the reports' copy ----------------------------------------------------------
# Sphinx takes a relative mathjax_path as relative to _static/: the book is reports/book/, the copy
# reports/mathjax/. The configuration names the fonts the copy has (tools/copy_mathjax.py's biped.js), and
# processClass overrides the tex2jax_ignore class myst-nb puts around every page.
mathjax_path = "../../mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML-full,Safe,biped"
mathjax2_config = {
    "tex2jax": {"inlineMath": [["\\(", "\\)"]], "displayMath": [["\\[", "\\]"]], "processEscapes": True,
                "processClass": "math|output_area|cell_output|tex2jax_process", "ignoreClass": "tex2jax_ignore"},
    "HTML-CSS": {"availableFonts": [], "preferredFont": None, "webFont": "STIX-Web", "imageFont": None},
}

# -- the pages -----------------------------------------------------------------------------------------
html_theme = "sphinx_book_theme"
html_title = "Forward jump of a 4-link biped"
html_theme_options = {
    "show_navbar_depth": 1,
    "show_toc_level": 2,
    "use_download_button": False,
    "use_fullscreen_button": False,
    "use_repository_button": False,
    "home_page_in_toc": True,
    "navigation_with_keys": False,
}
html_last_updated_fmt = None
html_copy_source = False
html_show_sourcelink = False
html_show_sphinx = False
suppress_warnings = ["mystnb.unknown_mime_type"]
exclude_patterns = []
