"""Import this before nbformat (or papermill, nbconvert) to skip a start-up cost the tools do not need.

nbformat validates notebooks with jsonschema, and jsonschema registers a checker for the ``iri`` string
format when the optional package ``rfc3987_syntax`` is installed (here it is, for jupyter-events);
importing that package builds a Lark grammar and took 1.35 s of every tool's start (``python -X importtime
-c "import papermill"``). nbformat's schemas (``nbformat/v4/*.json``) use no ``format`` keyword, so no
check is lost: marking the module as absent makes jsonschema leave that one checker out, as it does on
a machine without the package.
"""

import sys

sys.modules.setdefault("rfc3987_syntax", None)

if __name__ == "__main__":  # a module to import, not a command: --help says so
    import argparse

    argparse.ArgumentParser(prog="tools/skip_iri_format.py", description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
