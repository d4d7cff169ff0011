"""The book's heading anchors, Jupyter's way (book/conf.py's ``myst_heading_slug_func``; a module of its own
so that Sphinx can pickle a reference to it)."""

import re
import unicodedata


def jupyter_slug(text: str) -> str:
    """JupyterLab's and nbconvert's anchor of a heading: its text with spaces as '-', so that a notebook's
    in-page link [..](#Eq.-(12):-the-CoM-height-profile) finds its heading in the book too."""
    return re.sub(r"\s", "-", unicodedata.normalize("NFC", text.strip()))
