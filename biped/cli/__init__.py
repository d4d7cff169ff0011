"""The command line, ``python -m biped``: the entry point, the shared argument parsing and the ``jump`` and
``sweep`` commands.

No re-exports: import the module (``from biped.cli import ...``), so that a notebook's rebuild
set and Numba's cache key follow only what it uses.
"""
