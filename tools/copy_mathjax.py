"""Copy MathJax 2.7 from the jupyter-server-mathjax package into the reports, for offline math.

    python tools/copy_mathjax.py REPORTS_DIR/mathjax

Copies the part that ``MathJax.js?config=TeX-AMS-MML_HTMLorMML-full,Safe,biped`` loads (the combined TeX
configuration, its HTML-CSS output and STIX-Web fonts, the TeX extensions), leaving out the SVG output,
the localisations and the accessibility extensions, and writes ``config/biped.js``: the HTML-CSS output
on the bundled STIX-Web web fonts only (no font is looked for on the reader's machine or another host).
The folder is made beside its target and moved into place, so a reader never sees half a copy.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import shutil
from pathlib import Path

# the package's folder, found without importing the package (whose import loads all of Jupyter Server)
SOURCE = Path(importlib.util.find_spec("jupyter_server_mathjax").origin).resolve().parent / "static"

LEFT_OUT = ("localization", "jax/output/SVG", "extensions/a11y", "test", "unpacked", "docs")

CONFIG = """/* The reports' MathJax settings (tools/copy_mathjax.py): HTML-CSS output on the bundled STIX-Web fonts. */
MathJax.Hub.Config({
  "HTML-CSS": {availableFonts: [], preferredFont: null, webFont: "STIX-Web", imageFont: null},
  MathMenu: {showLocale: false, showRenderer: false},
  menuSettings: {zoom: "None"}
});
MathJax.Ajax.loadComplete("[MathJax]/config/biped.js");
"""


def copy(target: Path) -> None:
    target = Path(target)
    staging = target.with_name(f".{target.name}.tmp")
    shutil.rmtree(staging, ignore_errors=True)
    skip = {SOURCE / p for p in LEFT_OUT}
    shutil.copytree(SOURCE, staging, ignore=lambda folder, names: [n for n in names if Path(folder, n) in skip])
    (staging / "config" / "biped.js").write_text(CONFIG)
    # copytree keeps the package's file times; make's target is MathJax.js, so it gets the copy's time
    # (else it stays older than .venv/.installed and every `make reports` copies MathJax again)
    os.utime(staging / "MathJax.js")
    old = target.with_name(f".{target.name}.old")
    shutil.rmtree(old, ignore_errors=True)
    if target.exists():
        target.replace(old)
    staging.replace(target)
    shutil.rmtree(old, ignore_errors=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(prog="tools/copy_mathjax.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("target", type=Path, metavar="REPORTS_DIR/mathjax", help="the folder made (replaced whole)")
    copy(parser.parse_args().target)
